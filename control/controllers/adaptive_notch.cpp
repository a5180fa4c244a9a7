#include "control/controllers/adaptive_notch.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ambd::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Wraps to [-pi, pi). A phase that advanced by less than a turn costs one comparison.
double wrap_phase(double phi) noexcept {
  if (phi >= kPi || phi < -kPi) {
    phi = std::remainder(phi, kTwoPi);
    if (phi >= kPi) phi -= kTwoPi;
  }
  return phi;
}

// Wraps to (-pi, pi].
double wrap_pi(double a) noexcept {
  a = std::remainder(a, kTwoPi);
  if (a <= -kPi) a += kTwoPi;
  return a;
}

bool finite(std::complex<double> c) noexcept {
  return std::isfinite(c.real()) && std::isfinite(c.imag());
}

std::complex<double> correction_gain_of(double eps_rad_s, double theta_rad, double dt_s) noexcept {
  // 1 - e^{-c Ts}, computed as -expm1 so that it keeps its precision for eps Ts << 1.
  const std::complex<double> x = -eps_rad_s * dt_s * std::polar(1.0, theta_rad);
  // expm1 of a complex argument: e^{a} (cos b + j sin b) - 1 = expm1(a) cos b - 2 sin^2(b/2)
  // + j e^{a} sin b.
  const double a = x.real();
  const double b = x.imag();
  const double half_sin = std::sin(0.5 * b);
  const std::complex<double> em1(std::expm1(a) * std::cos(b) - 2.0 * half_sin * half_sin,
                                 std::exp(a) * std::sin(b));
  return -em1;
}

}  // namespace

std::string_view adaptive_notch_problem(const AdaptiveNotchParams& p) noexcept {
  if (!std::isfinite(p.dt_s) || p.dt_s <= 0.0) return "dt_s must be finite and > 0";
  if (!std::isfinite(p.eps_rad_s) || p.eps_rad_s < 0.0) {
    return "eps_rad_s must be finite and >= 0";
  }
  if (p.eps_rad_s * p.dt_s > 0.5) return "eps_rad_s * dt_s must be <= 0.5";
  if (!std::isfinite(p.theta_rad)) return "theta_rad must be finite";
  return {};
}

AdaptiveNotch::AdaptiveNotch(const AdaptiveNotchParams& params) : params_(params) {
  if (const std::string_view why = adaptive_notch_problem(params); !why.empty()) {
    throw std::invalid_argument("AdaptiveNotch: " + std::string(why));
  }
  update_gain();
}

void AdaptiveNotch::update_gain() noexcept {
  kappa_ = correction_gain_of(params_.eps_rad_s, params_.theta_rad, params_.dt_s);
}

AdaptiveNotchOutput AdaptiveNotch::step(double u1, double u2, double omega_rad_s) noexcept {
  if (!std::isfinite(u1) || !std::isfinite(u2) || !std::isfinite(omega_rad_s)) {
    ++rejected_;
    const std::complex<double> z = estimate();
    return {0.0, 0.0, z.real(), z.imag()};
  }
  const std::complex<double> p(std::cos(phi_rad_), std::sin(phi_rad_));
  const std::complex<double> z = w_ * p;
  const std::complex<double> e = std::complex<double>(u1, u2) - z;
  const std::complex<double> w_next = w_ + kappa_ * e * std::conj(p);
  if (!finite(e) || !finite(w_next)) {  // only inputs near the double range overflow
    ++rejected_;
    return {0.0, 0.0, z.real(), z.imag()};
  }
  w_ = w_next;
  phi_rad_ = wrap_phase(phi_rad_ + omega_rad_s * params_.dt_s);
  return {e.real(), e.imag(), z.real(), z.imag()};
}

bool AdaptiveNotch::set_theta(double theta_rad) noexcept {
  AdaptiveNotchParams p = params_;
  p.theta_rad = theta_rad;
  return adopt(p);
}

bool AdaptiveNotch::set_eps(double eps_rad_s) noexcept {
  AdaptiveNotchParams p = params_;
  p.eps_rad_s = eps_rad_s;
  return adopt(p);
}

bool AdaptiveNotch::adopt(const AdaptiveNotchParams& p) noexcept {
  if (!adaptive_notch_problem(p).empty()) return false;
  params_ = p;
  update_gain();
  return true;
}

void AdaptiveNotch::reset() noexcept {
  w_ = {0.0, 0.0};
  phi_rad_ = 0.0;
}

std::complex<double> AdaptiveNotch::estimate() const noexcept {
  return w_ * std::complex<double>(std::cos(phi_rad_), std::sin(phi_rad_));
}

std::complex<double> AdaptiveNotch::output_response(double omega_rad_s,
                                                    double w_rad_s) const noexcept {
  const std::complex<double> q = std::polar(1.0, w_rad_s * params_.dt_s);
  const std::complex<double> r = std::polar(1.0, omega_rad_s * params_.dt_s);
  return (q - r) / (q - r * (1.0 - kappa_));
}

double notch_phase_margin_rad(std::complex<double> s1, double theta_rad) noexcept {
  return 0.5 * kPi - std::abs(wrap_pi(std::arg(s1) + theta_rad));
}

double notch_optimal_theta_rad(std::complex<double> s1) noexcept {
  return wrap_pi(-std::arg(s1));
}

double notch_convergence_rate_per_s(const AdaptiveNotchParams& p,
                                    std::complex<double> s1) noexcept {
  const std::complex<double> kappa = correction_gain_of(p.eps_rad_s, p.theta_rad, p.dt_s);
  return -std::log(std::abs(1.0 - kappa * s1)) / p.dt_s;
}

std::complex<double> anf_continuous_output_response(double eps_rad_s, double theta_rad,
                                                    double omega_rad_s, double w_rad_s) noexcept {
  const std::complex<double> d(0.0, w_rad_s - omega_rad_s);
  return d / (d + eps_rad_s * std::polar(1.0, theta_rad));
}

namespace {
std::complex<double> paper_a_numerator(double eps, double th, double om,
                                       std::complex<double> s) noexcept {
  const double sn = std::sin(th);
  const double cs = std::cos(th);
  return eps * sn * s * s + 2.0 * om * eps * cs * s + eps * eps * om - om * om * eps * sn;
}
}  // namespace

std::complex<double> paper_a_eq14_g_anf(double eps_rad_s, double theta_rad, double omega_rad_s,
                                        std::complex<double> s) noexcept {
  const double om = omega_rad_s;
  return paper_a_numerator(eps_rad_s, theta_rad, om, s) /
         ((om - eps_rad_s * std::sin(theta_rad)) * (s * s + om * om));
}

std::complex<double> paper_a_eq15_x1_over_u1(double eps_rad_s, double theta_rad, double omega_rad_s,
                                             std::complex<double> s) noexcept {
  const double om = omega_rad_s;
  const double eps = eps_rad_s;
  const std::complex<double> den = s * s + 2.0 * eps * std::cos(theta_rad) * s + om * om -
                                   2.0 * om * eps * std::sin(theta_rad) + eps * eps;
  return paper_a_numerator(eps, theta_rad, om, s) / (om * den);
}

}  // namespace ambd::control
