#pragma once
// The sections of the daemon's loop that a daemon config and a supervised scenario share, one
// schema for both (docs/config.md): control_rate_hz, limiter, sanity, fault_injection; and the
// refusal of the keys they replaced, so that an old file fails naming the new key.
#include <string>
#include <vector>

#include "control/plant/plant.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/rig/fault_spec.hpp"
#include "daemon/rt/rt_loop.hpp"

namespace ambd::config {

/// "control_rate_hz": the control loop's rate [Hz], 100..100000, default 10000.
[[nodiscard]] double read_control_rate_hz(ObjectReader& root);

/// "limiter": {"current_limit_A", "slew_A_per_s"} and "sanity": {"max_displacement_m",
/// "stuck_samples"} into loop. Defaults: the plant's amplifier limit (amplifier_limit_A),
/// 4 x its clearance (clearance_m), LimiterConfig's and SanityConfig's others.
void read_limiter_and_sanity(ObjectReader& root, double amplifier_limit_A, double clearance_m,
                             daemon::LoopConfig& loop);

/// "fault_injection": {"enabled" (false), "faults" ([])}: the faults are always validated
/// (read_faults), injected only when enabled.
struct FaultInjection {
  bool enabled = false;
  std::vector<daemon::FaultSpec> faults;
};
/// end_s: the latest fault t_s allowed. rig_takes_unbalance: unbalance steps are allowed (the
/// sim rig's plant takes them; a real rotor does not).
[[nodiscard]] FaultInjection read_fault_injection(ObjectReader& root, const plant::Plant& plant,
                                                  double end_s, bool rig_takes_unbalance = true);

/// Refuses the keys of the older schema, naming what replaced them: a scenario's
/// "loop" (limiter.*, sanity.*, sim_rig.motor_accel_hz_per_s) and "faults"
/// (fault_injection.faults), the daemon config's "rt.rate_hz" (control_rate_hz).
void refuse_old_loop_keys(const ObjectReader& root);

}  // namespace ambd::config
