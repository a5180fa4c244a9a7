#include "control/controllers/generalized_notch.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace ambd::control {
namespace {

bool finite(std::complex<double> c) noexcept {
  return std::isfinite(c.real()) && std::isfinite(c.imag());
}

}  // namespace

GeneralizedNotchTable::GeneralizedNotchTable(std::size_t axes, std::size_t orders, double first_hz,
                                             double step_hz, std::size_t points)
    : axes_(axes), orders_(orders), first_hz_(first_hz), step_hz_(step_hz), points_(points) {
  if (axes == 0 || axes > kMaxAxes) {
    throw std::invalid_argument("GeneralizedNotchTable: axes must be 1..4");
  }
  if (orders == 0 || orders > kMaxGnfOrders) {
    throw std::invalid_argument("GeneralizedNotchTable: orders must be 1..4");
  }
  if (!(std::isfinite(first_hz) && first_hz >= 0.0 && std::isfinite(step_hz) && step_hz > 0.0)) {
    throw std::invalid_argument("GeneralizedNotchTable: first_hz >= 0 and step_hz > 0, finite");
  }
  if (points == 0) throw std::invalid_argument("GeneralizedNotchTable: no grid points");
  matrices_.assign(points * orders, GnfMatrix{});
}

void GeneralizedNotchTable::set(std::size_t point, std::size_t order_index, const GnfMatrix& t) {
  if (point >= points_ || order_index >= orders_) {
    throw std::invalid_argument("GeneralizedNotchTable::set: index out of range");
  }
  for (const std::complex<double>& v : t) {
    if (!finite(v)) throw std::invalid_argument("GeneralizedNotchTable::set: non-finite entry");
  }
  matrices_[point * orders_ + order_index] = t;
}

void GeneralizedNotchTable::lookup(double speed_hz, std::size_t order_index,
                                   GnfMatrix& out) const noexcept {
  const double s = (std::abs(speed_hz) - first_hz_) / step_hz_;
  if (!(s > 0.0) || points_ == 1) {  // below the grid, or NaN (callers reject NaN first)
    out = matrices_[order_index];
    return;
  }
  const double last = static_cast<double>(points_ - 1);
  if (s >= last) {
    out = matrices_[(points_ - 1) * orders_ + order_index];
    return;
  }
  const auto i = static_cast<std::size_t>(s);
  const double f = s - static_cast<double>(i);
  const GnfMatrix& a = matrices_[i * orders_ + order_index];
  const GnfMatrix& b = matrices_[(i + 1) * orders_ + order_index];
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = a[k] + f * (b[k] - a[k]);
}

std::string_view generalized_notch_problem(const GeneralizedNotchParams& p) noexcept {
  if (p.axes == 0 || p.axes > kMaxAxes) return "axes must be 1..4";
  if (!std::isfinite(p.dt_s) || p.dt_s <= 0.0) return "dt_s must be finite and > 0";
  if (p.orders.empty() || p.orders.size() > kMaxGnfOrders) return "1 to 4 harmonic orders";
  if (p.eps_rad_s.size() != p.orders.size()) return "one eps_rad_s per order";
  for (std::size_t i = 0; i < p.orders.size(); ++i) {
    if (p.orders[i] < 1 || p.orders[i] > 32) return "orders must be 1..32";
    for (std::size_t j = 0; j < i; ++j) {
      if (p.orders[j] == p.orders[i]) return "an order is listed twice";
    }
    const double eps = p.eps_rad_s[i];
    if (!std::isfinite(eps) || eps < 0.0) return "eps_rad_s must be finite and >= 0";
    if (eps * p.dt_s > 0.05) return "eps_rad_s * dt_s must be <= 0.05 (averaging)";
  }
  return {};
}

GeneralizedNotch::GeneralizedNotch(const GeneralizedNotchParams& params,
                                   GeneralizedNotchTable table)
    : params_(params), table_(std::move(table)), axes_(params.axes), orders_(params.orders.size()) {
  if (const std::string_view why = generalized_notch_problem(params); !why.empty()) {
    throw std::invalid_argument("GeneralizedNotch: " + std::string(why));
  }
  if (table_.axes() != axes_ || table_.orders() != orders_) {
    throw std::invalid_argument("GeneralizedNotch: the table's axes or orders differ");
  }
  for (std::size_t o = 0; o < orders_; ++o) {
    order_[o] = params.orders[o];
    eps_ts_[o] = params.eps_rad_s[o] * params.dt_s;
  }
}

void GeneralizedNotch::refresh_gains(double speed_hz) noexcept {
  const bool reverse = speed_hz < 0.0;
  for (std::size_t o = 0; o < orders_; ++o) {
    GnfMatrix& g = gain_[o];
    table_.lookup(speed_hz, o, g);
    const std::complex<double> scale = -eps_ts_[o] * phase_;
    for (std::complex<double>& v : g) v = scale * (reverse ? std::conj(v) : v);
  }
  gain_speed_hz_ = speed_hz;
  gain_valid_ = true;
}

void GeneralizedNotch::step(const GnfErrors& error, double angle_rad, double speed_hz,
                            AxisArray& out_A) noexcept {
  bool ok = std::isfinite(angle_rad) && std::isfinite(speed_hz);
  for (std::size_t o = 0; ok && o < orders_; ++o) {
    for (std::size_t a = 0; a < axes_; ++a) ok = ok && std::isfinite(error[o][a]);
  }
  if (!ok) {
    ++rejected_;
    out_A = out_;
    return;
  }
  if (!gain_valid_ || speed_hz != gain_speed_hz_) refresh_gains(speed_hz);

  const std::complex<double> rotor = std::polar(1.0, angle_rad);
  AxisArray out{};
  std::array<std::array<std::complex<double>, kMaxAxes>, kMaxGnfOrders> next = c_;
  for (std::size_t o = 0; o < orders_; ++o) {
    // e^{j h phi} by repeated products: exact enough for h <= 32 (error ~ h * 1e-16).
    std::complex<double> r(1.0, 0.0);
    for (int k = 0; k < order_[o]; ++k) r *= rotor;
    std::array<std::complex<double>, kMaxAxes> d{};
    const std::complex<double> demod = 2.0 * std::conj(r);
    for (std::size_t a = 0; a < axes_; ++a) {
      out[a] += (c_[o][a] * r).real();
      d[a] = error[o][a] * demod;
    }
    const GnfMatrix& g = gain_[o];
    for (std::size_t a = 0; a < axes_; ++a) {
      std::complex<double> acc(0.0, 0.0);
      for (std::size_t b = 0; b < axes_; ++b) acc += g[a * kMaxAxes + b] * d[b];
      next[o][a] += acc;
      if (!finite(next[o][a])) ok = false;  // only inputs near the double range overflow
    }
  }
  for (std::size_t a = 0; a < axes_; ++a) ok = ok && std::isfinite(out[a]);
  if (!ok) {
    ++rejected_;
    out_A = out_;
    return;
  }
  c_ = next;
  out_ = out;
  out_A = out;
}

void GeneralizedNotch::reset() noexcept {
  for (auto& row : c_) row.fill({0.0, 0.0});
  out_.fill(0.0);
}

bool GeneralizedNotch::set_phase(double theta_rad) noexcept {
  if (!std::isfinite(theta_rad)) return false;
  phase_ = std::polar(1.0, theta_rad);
  gain_valid_ = false;
  return true;
}

double GeneralizedNotch::largest_coefficient() const noexcept {
  double m = 0.0;
  for (std::size_t o = 0; o < orders_; ++o) {
    for (std::size_t a = 0; a < axes_; ++a) m = std::max(m, std::abs(c_[o][a]));
  }
  return m;
}

}  // namespace ambd::control
