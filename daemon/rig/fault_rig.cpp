#include "daemon/rig/fault_rig.hpp"

#include <stdexcept>

#include "daemon/rig/monotonic_clock.hpp"

namespace ambd::daemon {
namespace {

void spin_for(double seconds) noexcept {
  const double start_s = monotonic_s();
  while (monotonic_s() - start_s < seconds) {
  }
}

}  // namespace

FaultRig::FaultRig(Rig& inner, FaultInjector& faults, plant::UnbalanceStep* unbalance,
                   const FaultRigConfig& config)
    : ForwardingRig(inner), faults_(faults), unbalance_(unbalance), config_(config) {
  if (faults.axes() != inner.axes()) {
    throw std::invalid_argument("fault rig: the faults are for another number of axes");
  }
  for (std::size_t i = 0; i < faults.size(); ++i) {
    if (faults.spec(i).component == FaultComponent::kUnbalance && unbalance == nullptr) {
      throw std::invalid_argument(
          "fault rig: an unbalance fault needs a rig whose rotor takes it (the sim rig)");
    }
  }
}

RigStatus FaultRig::read(RigSample& sample) noexcept {
  faults_.begin_period(inner().time_s());
  const RigStatus status = inner().read(sample);
  if (status == RigStatus::kDeactivate) return status;
  faults_.corrupt(sample.measurement);
  if (config_.spin_for_loop_faults) {
    double spin_s = faults_.loop_extra_s();
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      const FaultSpec& f = faults_.spec(i);
      if (f.kind == FaultKind::kStall && faults_.started(i)) spin_s += f.duration_s;
    }
    if (spin_s > 0.0) spin_for(spin_s);
  }
  return status;
}

RigStatus FaultRig::write(const RigCommand& command) noexcept {
  RigCommand faulted = command;
  faults_.corrupt_command(faulted.current_ref_A);
  const FaultInjector::UnbalanceAdded u = faults_.unbalance();
  if (u.changed && unbalance_ != nullptr) {
    (void)unbalance_->set_added_unbalance(u.eccentricity_m, u.phase_rad);
  }
  return inner().write(faulted);
}

}  // namespace ambd::daemon
