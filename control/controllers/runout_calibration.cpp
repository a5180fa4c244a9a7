#include "control/controllers/runout_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ambd::control {
namespace {

bool finite(std::complex<double> c) noexcept {
  return std::isfinite(c.real()) && std::isfinite(c.imag());
}

// e^{j h phi} for h = 0 .. max_order, by repeated multiplication of one e^{j phi}.
void rotor_powers(double angle_rad, int max_order,
                  std::array<std::complex<double>, kMaxRunoutOrder + 1>& p) noexcept {
  const std::complex<double> e1(std::cos(angle_rad), std::sin(angle_rad));
  p[0] = 1.0;
  for (int h = 1; h <= max_order; ++h) p[static_cast<std::size_t>(h)] = p[h - 1] * e1;
}

int max_order_of(const RunoutTable& t) noexcept {
  int m = 0;
  for (std::size_t i = 0; i < t.order_count(); ++i) m = std::max(m, t.order(i));
  return m;
}

}  // namespace

RunoutTable::RunoutTable(std::size_t axes, std::span<const int> orders) : axes_(axes) {
  if (axes == 0 || axes > kMaxAxes) throw std::invalid_argument("RunoutTable: axes 1..kMaxAxes");
  if (orders.size() > kMaxRunoutOrders) {
    throw std::invalid_argument("RunoutTable: at most kMaxRunoutOrders orders");
  }
  for (std::size_t i = 0; i < orders.size(); ++i) {
    if (orders[i] < 1 || orders[i] > kMaxRunoutOrder) {
      throw std::invalid_argument("RunoutTable: orders must be in 1..kMaxRunoutOrder");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (orders[j] == orders[i]) throw std::invalid_argument("RunoutTable: repeated order");
    }
    orders_[i] = orders[i];
  }
  order_count_ = orders.size();
}

std::size_t RunoutTable::index_of(int h) const noexcept {
  for (std::size_t i = 0; i < order_count_; ++i) {
    if (orders_[i] == h) return i;
  }
  return order_count_;
}

bool RunoutTable::set_coefficient(std::size_t axis, std::size_t i,
                                  std::complex<double> c) noexcept {
  if (axis >= axes_ || i >= order_count_ || !finite(c)) return false;
  coeff_[axis][i] = c;
  return true;
}

bool RunoutTable::set_sine(std::size_t axis, std::size_t i, double amplitude_m,
                           double phase_rad) noexcept {
  // A sin(h phi + p) = Re(A e^{j (p - pi/2)} e^{j h phi}).
  return set_coefficient(axis, i, std::polar(amplitude_m, phase_rad - 0.5 * std::numbers::pi));
}

double RunoutTable::amplitude_m(std::size_t axis, std::size_t i) const noexcept {
  return std::abs(coeff_[axis][i]);
}

double RunoutTable::sine_phase_rad(std::size_t axis, std::size_t i) const noexcept {
  return std::remainder(std::arg(coeff_[axis][i]) + 0.5 * std::numbers::pi, 2.0 * std::numbers::pi);
}

void RunoutTable::evaluate(double angle_rad, AxisArray& out) const noexcept {
  if (!std::isfinite(angle_rad)) {
    out.fill(0.0);
    return;
  }
  evaluate(std::complex<double>(std::cos(angle_rad), std::sin(angle_rad)), out);
}

void RunoutTable::evaluate(std::complex<double> rotor_phasor, AxisArray& out) const noexcept {
  out.fill(0.0);
  if (order_count_ == 0 || !finite(rotor_phasor)) return;
  std::array<std::complex<double>, kMaxRunoutOrder + 1> p;
  p[0] = 1.0;
  const int max_order = max_order_of(*this);
  for (int h = 1; h <= max_order; ++h) {
    p[static_cast<std::size_t>(h)] = p[static_cast<std::size_t>(h - 1)] * rotor_phasor;
  }
  for (std::size_t a = 0; a < axes_; ++a) {
    double r = 0.0;
    for (std::size_t i = 0; i < order_count_; ++i) {
      r += (coeff_[a][i] * p[static_cast<std::size_t>(orders_[i])]).real();
    }
    out[a] = r;
  }
}

std::string_view runout_estimator_problem(const RunoutEstimatorParams& p) noexcept {
  if (!(std::isfinite(p.dt_s) && p.dt_s > 0.0)) return "dt_s must be finite and > 0";
  if (!(std::isfinite(p.eps_rad_s) && p.eps_rad_s > 0.0)) return "eps_rad_s must be > 0";
  if (p.eps_rad_s * p.dt_s > 0.05) return "eps_rad_s * dt_s must be <= 0.05";
  if (!std::isfinite(p.theta_rad)) return "theta_rad must be finite";
  if (!(p.settle_tolerance > 0.0 && p.settle_tolerance <= 1.0)) {
    return "settle_tolerance must be in (0, 1]";
  }
  return {};
}

RunoutEstimator::RunoutEstimator(const RunoutEstimatorParams& params, const RunoutTable& layout)
    : params_(params), estimate_(layout), sum_(layout), average_(layout) {
  if (const std::string_view why = runout_estimator_problem(params); !why.empty()) {
    throw std::invalid_argument("RunoutEstimator: " + std::string(why));
  }
  gain_ = std::polar(2.0 * params.eps_rad_s * params.dt_s, params.theta_rad);
  reset();
}

void RunoutEstimator::reset() noexcept {
  for (std::size_t a = 0; a < estimate_.axes(); ++a) {
    for (std::size_t i = 0; i < estimate_.order_count(); ++i) {
      (void)estimate_.set_coefficient(a, i, {0.0, 0.0});
      (void)sum_.set_coefficient(a, i, {0.0, 0.0});
      (void)average_.set_coefficient(a, i, {0.0, 0.0});
    }
  }
  estimate_.set_valid(false);
  travelled_rad_ = 0.0;
  samples_ = 0;
  revolutions_ = 0;
  revolution_change_ = std::numeric_limits<double>::infinity();
}

RunoutTable RunoutEstimator::revolution_average() const noexcept {
  return revolutions_ > 0 ? average_ : estimate_;
}

void RunoutEstimator::step(double angle_rad, const AxisArray& displacement_m,
                           AxisArray& blind_m) noexcept {
  blind_m = displacement_m;
  if (!std::isfinite(angle_rad)) return;
  std::array<std::complex<double>, kMaxRunoutOrder + 1> p;
  rotor_powers(angle_rad, max_order_of(estimate_), p);
  const std::size_t n = estimate_.order_count();
  for (std::size_t a = 0; a < estimate_.axes(); ++a) {
    const double x = displacement_m[a];
    if (!std::isfinite(x)) continue;
    double r = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      r += (estimate_.coefficient(a, i) * p[static_cast<std::size_t>(estimate_.order(i))]).real();
    }
    const double e = x - r;
    blind_m[a] = e;
    for (std::size_t i = 0; i < n; ++i) {
      const std::complex<double> c =
          estimate_.coefficient(a, i) +
          gain_ * e * std::conj(p[static_cast<std::size_t>(estimate_.order(i))]);
      (void)estimate_.set_coefficient(a, i, c);
    }
  }
  // Revolution average, weighted by the angle each sample advanced (trapezoid-free: the
  // estimate moves by a tiny step per sample, so the rectangle rule is exact enough).
  const double advance =
      samples_ == 0 ? 0.0 : std::remainder(angle_rad - last_angle_rad_, 2.0 * std::numbers::pi);
  last_angle_rad_ = angle_rad;
  ++samples_;
  if (!(advance > 0.0)) return;
  double weight = advance;
  const double left = 2.0 * std::numbers::pi - travelled_rad_;
  const bool completes = advance >= left;
  if (completes) weight = left;
  for (std::size_t a = 0; a < estimate_.axes(); ++a) {
    for (std::size_t i = 0; i < n; ++i) {
      (void)sum_.set_coefficient(a, i,
                                 sum_.coefficient(a, i) + weight * estimate_.coefficient(a, i));
    }
  }
  travelled_rad_ += weight;
  if (!completes) return;
  const double carry = advance - weight;  // the part of this sample in the next revolution
  double moved_m = 0.0;
  double largest_m = 1e-9;  // a table of no runout settles to within a nanometre
  for (std::size_t a = 0; a < estimate_.axes(); ++a) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::complex<double> average = sum_.coefficient(a, i) / (2.0 * std::numbers::pi);
      moved_m = std::max(moved_m, std::abs(average - average_.coefficient(a, i)));
      largest_m = std::max(largest_m, std::abs(average));
      (void)average_.set_coefficient(a, i, average);
      (void)sum_.set_coefficient(a, i, carry * estimate_.coefficient(a, i));
    }
  }
  travelled_rad_ = carry;
  if (revolutions_ > 0) revolution_change_ = moved_m / largest_m;
  ++revolutions_;
}

}  // namespace ambd::control
