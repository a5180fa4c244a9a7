#include "daemon/rig/sim_rig.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ambd::daemon {

SimRig::SimRig(std::unique_ptr<plant::Plant> plant, double period_s, const SimRigConfig& config)
    : plant_(std::move(plant)), period_s_(period_s), config_(config) {
  if (!plant_) throw std::invalid_argument("SimRig: no plant");
  coil_switch_ = dynamic_cast<plant::CoilSwitch*>(plant_.get());
  if (!(period_s_ > 0.0) || !std::isfinite(period_s_)) {
    throw std::invalid_argument("SimRig: the period must be positive");
  }
  if (config.delay_samples < 0 || config.delay_samples > 16) {
    throw std::invalid_argument("SimRig: delay_samples must be in [0, 16]");
  }
  if (!(std::isfinite(config.motor_accel_hz_per_s) && config.motor_accel_hz_per_s >= 0.0)) {
    throw std::invalid_argument("SimRig: motor_accel_hz_per_s must be >= 0");
  }
  delay_line_.assign(static_cast<std::size_t>(config.delay_samples), control::AxisArray{});
  const auto names = plant_->signal_names();
  signals_.assign(names.size(), 0.0);
  const auto axis_names = plant_->axis_names();
  for (std::size_t a = 0; a < control::kMaxAxes; ++a) {
    force_index_[a] = names.size();
    if (a >= axis_names.size()) continue;
    const auto it = std::find(names.begin(), names.end(), "f_" + axis_names[a]);
    force_index_[a] = static_cast<std::size_t>(it - names.begin());
  }
}

RigStatus SimRig::read(RigSample& sample) noexcept {
  ++health_.reads;
  if (!plant_->finite()) {
    health_.ok = false;
    ++health_.errors;
    return RigStatus::kDeactivate;
  }
  sample.measurement = plant_->sample();
  sample.seq = ++seq_;
  sample.flagged_stale = false;
  sample.time_s = plant_->time_s();
  sample.age_periods = 0;
  plant_->signals(signals_);
  sample.has_plant_force = !signals_.empty();
  for (std::size_t a = 0; a < control::kMaxAxes; ++a) {
    const bool known = force_index_[a] < signals_.size();
    sample.plant_force_N[a] = known ? signals_[force_index_[a]] : 0.0;
    if (a < plant_->axes() && !known) sample.has_plant_force = false;
  }
  return RigStatus::kOk;
}

RigStatus SimRig::write(const RigCommand& command) noexcept {
  ++health_.writes;
  if (imposed_speed_hz_) {
    motor_speed_hz_ = *imposed_speed_hz_;
  } else {
    const double target =
        std::isfinite(command.speed_setpoint_hz) ? command.speed_setpoint_hz : 0.0;
    const double step = config_.motor_accel_hz_per_s * period_s_;
    motor_speed_hz_ = config_.motor_accel_hz_per_s <= 0.0
                          ? target
                          : std::clamp(target, motor_speed_hz_ - step, motor_speed_hz_ + step);
  }
  plant_->set_speed_hz(motor_speed_hz_);
  // Coils off: the amplifiers are disabled, no current whatever the references say.
  std::array<bool, control::kMaxAxes> energised{};
  for (std::size_t a = 0; a < control::kMaxAxes; ++a) {
    energised[a] = command.coils_on && command.axis_coils_on[a];
  }
  control::AxisArray now{};
  for (std::size_t a = 0; a < control::kMaxAxes; ++a) {
    if (energised[a]) now[a] = command.current_ref_A[a];
  }
  if (!delay_line_.empty()) {
    std::swap(now, delay_line_[next_]);
    next_ = (next_ + 1) % delay_line_.size();
    // Disabling the amplifiers is not delayed.
    for (std::size_t a = 0; a < control::kMaxAxes; ++a) {
      if (!energised[a]) now[a] = 0.0;
    }
  }
  // A coil-biased bearing loses its bias (and negative stiffness) with its amplifiers.
  if (coil_switch_ != nullptr) coil_switch_->set_coils_energised(energised);
  applied_A_ = now;
  plant_->step(period_s_, now);
  return RigStatus::kOk;
}

}  // namespace ambd::daemon
