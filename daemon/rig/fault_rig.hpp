#pragma once
// Fault injection as a rig of its own: a FaultRig wraps any Rig (the sim rig today, a CAN rig
// later) and passes every call through, corrupting what crosses the rig boundary on the way: the
// sample on the way in (sensor and speed faults), the command on the way out (amplifier faults:
// the current the rig is told to drive). Its clock is the wrapped rig's (Rig::time_s()), so a
// fault's t_s means the same on any rig.
//
// Two kinds act beyond the boundary. Unbalance steps change the rotor itself: they go to an
// UnbalanceStep (the sim rig's plant) given at construction; without one they are refused.
// Loop faults (overrun, stall) are the loop's own timing: with spin_for_loop_faults read()
// busy-waits the overrun's extra_s each period and a stall's duration_s once (ambd run: the
// loop's real clock then sees them); without it the caller plays them on a simulated clock
// from the injector's loop_extra_s() and its stall specs (ambd simulate).
//
// Real-time safe: read() and write() allocate nothing (the injector is allocated up front).
#include "control/plant/unbalance_step.hpp"
#include "daemon/rig/fault_injector.hpp"
#include "daemon/rig/forwarding_rig.hpp"

namespace ambd::daemon {

struct FaultRigConfig {
  bool spin_for_loop_faults = false;  ///< see the header comment
};

class FaultRig final : public ForwardingRig {
 public:
  /// Borrows all three; they must outlive it. unbalance: where unbalance steps go (null: a rig
  /// without one; the loaders refuse such faults, and this throws std::invalid_argument).
  FaultRig(Rig& inner, FaultInjector& faults, plant::UnbalanceStep* unbalance,
           const FaultRigConfig& config = {});

  /// The faults active at the wrapped rig's time are found, then its sample read and corrupted.
  RigStatus read(RigSample& sample) noexcept override;
  /// The command with the amplifier faults applied goes to the wrapped rig (after the unbalance
  /// the active steps add, if it changed).
  RigStatus write(const RigCommand& command) noexcept override;

  [[nodiscard]] const FaultInjector& faults() const noexcept { return faults_; }

 private:
  FaultInjector& faults_;
  plant::UnbalanceStep* unbalance_;
  FaultRigConfig config_;
};

}  // namespace ambd::daemon
