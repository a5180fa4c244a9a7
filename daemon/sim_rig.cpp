#include "daemon/sim_rig.hpp"

#include <cmath>
#include <stdexcept>

namespace ambd::daemon {

SimRig::SimRig(std::unique_ptr<plant::Plant> plant, double period_s)
    : plant_(std::move(plant)), period_s_(period_s) {
  if (!plant_) throw std::invalid_argument("SimRig: no plant");
  if (!(period_s_ > 0.0) || !std::isfinite(period_s_)) {
    throw std::invalid_argument("SimRig: the period must be positive");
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
  return RigStatus::kOk;
}

RigStatus SimRig::write(const RigCommand& command) noexcept {
  ++health_.writes;
  plant_->set_speed_hz(command.speed_setpoint_hz);
  // Coils off: the amplifiers are disabled, no current whatever the references say.
  const control::AxisArray zero{};
  plant_->step(period_s_, command.coils_on ? command.current_ref_A : zero);
  return RigStatus::kOk;
}

}  // namespace ambd::daemon
