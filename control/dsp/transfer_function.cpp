#include "control/dsp/transfer_function.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "control/dsp/polynomial.hpp"
#include "control/dsp/state_space.hpp"

namespace ambd::control {
namespace {

void require_finite(const std::vector<double>& p, const char* what) {
  for (double c : p) {
    if (!std::isfinite(c))
      throw std::invalid_argument(std::string(what) + ": non-finite coefficient");
  }
}

std::vector<double> strip_leading_zeros(std::vector<double> p) {
  std::size_t first = 0;
  while (first + 1 < p.size() && p[first] == 0.0) ++first;
  p.erase(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(first));
  return p;
}

void require_sample_time(double ts_s, const char* what) {
  if (!(std::isfinite(ts_s) && ts_s > 0.0)) {
    throw std::invalid_argument(std::string(what) + ": sampling period must be finite and > 0");
  }
}

}  // namespace

ContinuousTf::ContinuousTf(std::vector<double> num, std::vector<double> den) {
  require_finite(num, "ContinuousTf");
  require_finite(den, "ContinuousTf");
  if (num.empty()) num = {0.0};
  den_ = strip_leading_zeros(std::move(den));
  if (den_.empty() || den_[0] == 0.0) throw std::invalid_argument("ContinuousTf: zero denominator");
  num_ = strip_leading_zeros(std::move(num));
}

std::complex<double> ContinuousTf::evaluate(std::complex<double> s) const {
  return poly::evaluate(num_, s) / poly::evaluate(den_, s);
}

std::complex<double> ContinuousTf::frequency_response(double omega_rad_s) const {
  return evaluate({0.0, omega_rad_s});
}

DiscreteTf::DiscreteTf(std::vector<double> b, std::vector<double> a, double ts_s) : ts_s_(ts_s) {
  require_finite(b, "DiscreteTf");
  require_finite(a, "DiscreteTf");
  require_sample_time(ts_s, "DiscreteTf");
  if (a.empty() || a[0] == 0.0) throw std::invalid_argument("DiscreteTf: a[0] must be non-zero");
  if (b.empty()) b = {0.0};
  const double a0 = a[0];
  for (double& c : a) c /= a0;
  for (double& c : b) c /= a0;
  b_ = std::move(b);
  a_ = std::move(a);
}

std::complex<double> DiscreteTf::evaluate(std::complex<double> z) const {
  // Horner in q = z^-1 over coefficients stored lowest power of q first.
  const std::complex<double> q = 1.0 / z;
  std::complex<double> num = 0.0;
  for (auto it = b_.rbegin(); it != b_.rend(); ++it) num = num * q + *it;
  std::complex<double> den = 0.0;
  for (auto it = a_.rbegin(); it != a_.rend(); ++it) den = den * q + *it;
  return num / den;
}

std::complex<double> DiscreteTf::frequency_response(double omega_rad_s) const {
  return evaluate(std::polar(1.0, omega_rad_s * ts_s_));
}

DiscreteTf tustin(const ContinuousTf& h, double ts_s, double prewarp_rad_s) {
  require_sample_time(ts_s, "tustin");
  if (!h.proper()) throw std::invalid_argument("tustin: improper transfer function");
  if (!(std::isfinite(prewarp_rad_s) && prewarp_rad_s >= 0.0 &&
        prewarp_rad_s < std::numbers::pi / ts_s)) {
    throw std::invalid_argument("tustin: prewarp frequency must be in [0, pi/Ts)");
  }
  const double c =
      prewarp_rad_s == 0.0 ? 2.0 / ts_s : prewarp_rad_s / std::tan(prewarp_rad_s * ts_s / 2.0);
  const std::size_t n = h.order();

  // s^j -> c^j (1 - q)^j / (1 + q)^j; multiplying through by (1 + q)^n leaves
  // sum_j p_j c^j (1 - q)^j (1 + q)^(n - j), a polynomial in q = z^-1 (lowest power first).
  const std::vector<double> minus{1.0, -1.0};
  const std::vector<double> plus{1.0, 1.0};
  std::vector<std::vector<double>> basis(n + 1);  // basis[j] = (1 - q)^j (1 + q)^(n - j)
  for (std::size_t j = 0; j <= n; ++j) {
    std::vector<double> p{1.0};
    for (std::size_t k = 0; k < j; ++k) p = poly::multiply(p, minus);
    for (std::size_t k = j; k < n; ++k) p = poly::multiply(p, plus);
    basis[j] = std::move(p);
  }
  const auto substitute = [&](const std::vector<double>& highest_first) {
    std::vector<double> out(n + 1, 0.0);
    const std::size_t deg = highest_first.size() - 1;
    double cj = 1.0;
    for (std::size_t j = 0; j <= deg; ++j, cj *= c) {
      const double pj = highest_first[deg - j];  // coefficient of s^j
      for (std::size_t k = 0; k <= n; ++k) out[k] += pj * cj * basis[j][k];
    }
    return out;
  };
  return DiscreteTf(substitute(h.num()), substitute(h.den()), ts_s);
}

DiscreteTf zoh(const ContinuousTf& h, double ts_s) {
  require_sample_time(ts_s, "zoh");
  if (!h.proper()) throw std::invalid_argument("zoh: improper transfer function");
  return to_discrete_tf(zoh(to_state_space(h), ts_s));
}

}  // namespace ambd::control
