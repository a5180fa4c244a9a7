#include "daemon/config/loop_sections.hpp"

#include "control/plant/unbalance_step.hpp"
#include "daemon/config/fault_config.hpp"
#include "daemon/config/live_params.hpp"

namespace ambd::config {

double read_control_rate_hz(ObjectReader& root) {
  return root.number("control_rate_hz", daemon::LoopConfig{}.rate_hz, Range{100.0, 100000.0});
}

void read_limiter_and_sanity(ObjectReader& root, double amplifier_limit_A, double clearance_m,
                             daemon::LoopConfig& loop) {
  loop.limiter.current_limit_A = amplifier_limit_A;
  ObjectReader lim = root.object_or_empty("limiter");
  loop.limiter.current_limit_A = lim.number("current_limit_A", loop.limiter.current_limit_A,
                                            live_param_range("limiter.current_limit_A"));
  loop.limiter.slew_A_per_s = lim.number("slew_A_per_s", loop.limiter.slew_A_per_s,
                                         live_param_range("limiter.slew_A_per_s"));
  lim.finish();
  loop.sanity.max_displacement_m = 4.0 * clearance_m;
  ObjectReader san = root.object_or_empty("sanity");
  loop.sanity.max_displacement_m =
      san.number("max_displacement_m", loop.sanity.max_displacement_m, kPositive);
  loop.sanity.stuck_samples = static_cast<std::uint32_t>(
      san.integer("stuck_samples", loop.sanity.stuck_samples, 0, 1000000));
  san.finish();
}

FaultInjection read_fault_injection(ObjectReader& root, const plant::Plant& plant, double end_s,
                                    bool rig_takes_unbalance) {
  FaultInjection out;
  ObjectReader fi = root.object_or_empty("fault_injection");
  out.enabled = fi.boolean("enabled", false);
  if (fi.has("faults")) {
    out.faults = read_faults(
        fi.array("faults"), plant.axis_names(), end_s,
        rig_takes_unbalance && dynamic_cast<const plant::UnbalanceStep*>(&plant) != nullptr);
  }
  fi.finish();
  return out;
}

void refuse_old_loop_keys(const ObjectReader& root) {
  // Straight on the JSON, not through the accessors: an old key is no part of the schema.
  const nlohmann::json& v = root.value();
  if (v.contains("loop") && v.at("loop").is_object()) {
    const ObjectReader loop(root.source(), v.at("loop"), root.pointer() + "/loop");
    loop.refuse_renamed("current_limit_A", "`limiter.current_limit_A`");
    loop.refuse_renamed("slew_A_per_s", "`limiter.slew_A_per_s`");
    loop.refuse_renamed("max_displacement_m", "`sanity.max_displacement_m`");
    loop.refuse_renamed("stuck_samples", "`sanity.stuck_samples`");
    loop.refuse_renamed("motor_accel_hz_per_s", "`sim_rig.motor_accel_hz_per_s`");
  }
  root.refuse_renamed("loop", "`limiter`, `sanity` and `sim_rig`");
  root.refuse_renamed("faults", "`fault_injection.faults` (with `fault_injection.enabled`: true)");
  if (v.contains("rt") && v.at("rt").is_object()) {
    const ObjectReader rt(root.source(), v.at("rt"), root.pointer() + "/rt");
    rt.refuse_renamed("rate_hz", "`control_rate_hz`");
  }
}

}  // namespace ambd::config
