#include "control/dsp/signal_stats.hpp"

#include <cmath>
#include <limits>

namespace ambd::control {

double peak_abs(std::span<const double> signal) noexcept {
  if (signal.empty()) return std::numeric_limits<double>::quiet_NaN();
  double peak = 0.0;
  for (const double x : signal) {
    // std::max would let a NaN vanish depending on where it sits.
    if (std::isnan(x)) return std::numeric_limits<double>::quiet_NaN();
    peak = std::fmax(peak, std::abs(x));
  }
  return peak;
}

double rms(std::span<const double> signal) noexcept {
  if (signal.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum_sq = 0.0;
  for (const double x : signal) sum_sq += x * x;
  return std::sqrt(sum_sq / static_cast<double>(signal.size()));
}

double mean(std::span<const double> signal) noexcept {
  if (signal.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (const double x : signal) sum += x;
  return sum / static_cast<double>(signal.size());
}

SignalRange range(std::span<const double> signal) noexcept {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (signal.empty()) return {kNaN, kNaN};
  SignalRange r{signal.front(), signal.front()};
  for (const double x : signal) {
    if (std::isnan(x)) return {kNaN, kNaN};
    r.min = std::fmin(r.min, x);
    r.max = std::fmax(r.max, x);
  }
  return r;
}

}  // namespace ambd::control
