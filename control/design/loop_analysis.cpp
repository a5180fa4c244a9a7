#include "control/design/loop_analysis.hpp"

#include <numbers>
#include <stdexcept>

namespace ambd::control {
namespace {

StateSpace axis_channel(const plant::LinearModel& p, std::size_t axis) {
  if (axis >= static_cast<std::size_t>(p.b.cols()) ||
      axis >= static_cast<std::size_t>(p.c.rows())) {
    throw std::invalid_argument("SampledAxisLoop: axis out of range");
  }
  const auto a = static_cast<Eigen::Index>(axis);
  StateSpace s;
  s.A = p.a;
  s.B = p.b.col(a);
  s.C = p.c.row(a);
  s.D = p.d.block(a, a, 1, 1);
  return s;
}

}  // namespace

SampledAxisLoop::SampledAxisLoop(const plant::LinearModel& plant, std::size_t axis,
                                 ControllerResponse controller, double ts_s, int delay_samples)
    : plant_zoh_(zoh(axis_channel(plant, axis), ts_s)),
      controller_(std::move(controller)),
      ts_s_(ts_s),
      delay_samples_(delay_samples) {}

std::complex<double> SampledAxisLoop::plant_response(double omega_rad_s) const {
  const std::complex<double> z_inv = std::polar(1.0, -omega_rad_s * ts_s_);
  return frequency_response(plant_zoh_, omega_rad_s)(0, 0) * std::pow(z_inv, delay_samples_);
}

std::complex<double> SampledAxisLoop::operator()(double omega_rad_s) const {
  // The controller maps the error ref - x to current and the plant current to x, so the
  // negative feedback sign is already in the error: L = C P.
  return controller_(omega_rad_s) * plant_response(omega_rad_s);
}

LoopFigures sampled_loop_figures(const SampledAxisLoop& loop, double ts_s) {
  const double nyquist_rad_s = std::numbers::pi / ts_s;
  return loop_figures([&loop](double w) { return loop(w); }, 1.0, 0.999 * nyquist_rad_s, 6000);
}

}  // namespace ambd::control
