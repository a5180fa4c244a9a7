#pragma once
// Test helper: runs a DiscreteTf as its textbook difference equation, the independent reference
// that the runtime filters are checked against.
#include <cstddef>
#include <vector>

#include "control/dsp/transfer_function.hpp"

namespace ambd::test {

/// y_k = sum_i b_i x_{k-i} - sum_{i>=1} a_i y_{k-i}, from zero initial conditions.
inline std::vector<double> difference_equation(const control::DiscreteTf& h,
                                               const std::vector<double>& x) {
  const std::vector<double>& b = h.b();
  const std::vector<double>& a = h.a();
  std::vector<double> y(x.size(), 0.0);
  for (std::size_t k = 0; k < x.size(); ++k) {
    double acc = 0.0;
    for (std::size_t i = 0; i < b.size() && i <= k; ++i) acc += b[i] * x[k - i];
    for (std::size_t i = 1; i < a.size() && i <= k; ++i) acc -= a[i] * y[k - i];
    y[k] = acc;
  }
  return y;
}

}  // namespace ambd::test
