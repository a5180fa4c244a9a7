#include "control/controllers/pid_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace ambd::control {
namespace {

std::size_t checked_axes(std::size_t axes) {
  if (axes == 0 || axes > kMaxAxes) {
    throw std::invalid_argument("PidController: axes must be in 1..kMaxAxes");
  }
  return axes;
}

// Pid has no default state worth having, so the array is built element by element; unused
// slots past the axis count hold copies of axis 0 and are never stepped.
template <std::size_t... I>
std::array<Pid, kMaxAxes> make_pids(std::span<const PidGains> gains, double ts_s,
                                    std::index_sequence<I...>) {
  return {Pid(gains[I < gains.size() ? I : 0], ts_s)...};
}

}  // namespace

PidController::PidController(std::size_t axes, const PidGains& gains, double ts_s)
    : axes_(checked_axes(axes)),
      pids_(make_pids(std::span<const PidGains>(&gains, 1), ts_s,
                      std::make_index_sequence<kMaxAxes>{})) {}

PidController::PidController(std::span<const PidGains> gains, double ts_s)
    : axes_(checked_axes(gains.size())),
      pids_(make_pids(gains, ts_s, std::make_index_sequence<kMaxAxes>{})) {}

void PidController::step(const Measurement& measurement, const AxisArray& position_ref_m,
                         AxisArray& current_ref_A) noexcept {
  for (std::size_t a = 0; a < kMaxAxes; ++a) {
    if (a < axes_) {
      const double x = measurement.displacement_m[a];
      current_ref_A[a] = pids_[a].step(position_ref_m[a] - x, x) + bias_A_[a];
    } else {
      current_ref_A[a] = 0.0;
    }
  }
}

void PidController::reset() noexcept {
  for (Pid& pid : pids_) pid.reset();
}

void PidController::track(const AxisArray& current_A) noexcept {
  for (std::size_t a = 0; a < axes_; ++a) pids_[a].track(current_A[a] - bias_A_[a]);
}

double PidController::bounded_command(std::size_t a, double u_A, double limit_A) const noexcept {
  const double v = std::clamp(u_A, -limit_A, limit_A);
  return std::isfinite(v) ? v : pids_[a].output_A() + bias_A_[a];
}

bool PidController::set_bias(const AxisArray& bias_A) noexcept {
  for (std::size_t a = 0; a < kMaxAxes; ++a) {
    if (!std::isfinite(bias_A[a])) return false;
  }
  for (std::size_t a = 0; a < kMaxAxes; ++a) bias_A_[a] = a < axes_ ? bias_A[a] : 0.0;
  return true;
}

bool PidController::set_gains(std::size_t axis, const PidGains& gains) noexcept {
  if (axis >= axes_) return false;
  return pids_[axis].set_gains(gains);
}

bool PidController::set_gains_bumpless(const PidGains& gains) noexcept {
  if (!pid_gains_problem(gains, pids_[0].ts_s()).empty()) return false;
  for (std::size_t a = 0; a < axes_; ++a) (void)pids_[a].set_gains_bumpless(gains);
  return true;
}

LiveGains PidController::live_gains() const noexcept {
  LiveGains g;
  g.pid = pids_[0].gains();
  return g;
}

}  // namespace ambd::control
