#include "daemon/config/daemon_config.hpp"

#include <stdexcept>

#include "daemon/config/controller_factory.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/loop_sections.hpp"
#include "daemon/config/plant_factory.hpp"
#include "daemon/config/plant_params.hpp"
#include "daemon/config/rig_config.hpp"
#include "daemon/config/supervisor_config.hpp"
#include "supervisor/supervisor.hpp"

namespace ambd::daemon {
using config::ObjectReader;

DaemonConfig load_daemon_config(const std::string& path, nlohmann::ordered_json* effective) {
  DaemonConfig c;
  c.file = path;
  const config::JsonSource src = config::load_json_file(path);
  ObjectReader root(src, src.root, "");
  root.schema_section("daemon config");
  if (effective != nullptr) root.record_effective(*effective);
  (void)root.string("description", "");
  c.seed = static_cast<std::uint64_t>(root.integer("seed", 1, 0, 1L << 62));
  c.computation_delay_samples =
      static_cast<int>(root.integer("computation_delay_samples", 1, 0, 16));
  config::refuse_old_loop_keys(root);

  // The rate first: the period is needed to build the plant and the controller.
  c.loop.rate_hz = config::read_control_rate_hz(root);
  ObjectReader rt = root.object_or_empty("rt");
  c.loop.rt.priority = static_cast<int>(rt.integer("priority", c.loop.rt.priority, 1, 99));
  c.loop.rt.cpu = static_cast<int>(rt.integer("cpu", c.loop.rt.cpu, -1, 1023));
  c.loop.allow_non_realtime = rt.boolean("allow_non_realtime", false);
  rt.finish();
  const double period_s = 1.0 / c.loop.rate_hz;

  // The rig, and the plant the controller is designed on: the sim rig's own, or the CAN rig's
  // design plant from its description.
  RigAndPlant rig = read_rig_and_plant(root, c.seed, c.loop.rate_hz);
  c.plant = std::move(rig.plant);
  c.rig = std::move(rig.rig);
  c.loop.pacing = c.rig.pacing;
  const double clearance_m = rig.clearance_m;
  const double amplifier_limit_A = rig.current_limit_A;
  c.design_force = rig.design_force;

  c.controller = config::read_controller_value(root, c.plant->axes(), period_s);
  c.supervisor =
      config::read_supervisor_value(root, c.plant->axes(), clearance_m, rig.accel_bound_m_per_s2);
  try {
    const supervisor::Supervisor check(c.supervisor);
  } catch (const std::invalid_argument& e) {
    root.fail("supervisor", e.what());
  }

  config::read_limiter_and_sanity(root, amplifier_limit_A, clearance_m, c.loop);
  ObjectReader rc = root.object_or_empty("runout_calibration");
  c.loop.runout.max_speed_hz = rc.number("max_speed_hz", c.loop.runout.max_speed_hz, {0.1, 100.0});
  rc.finish();
  if (root.has("duration_s")) c.duration_s = root.number("duration_s", config::kPositive);
  config::FaultInjection faults =
      config::read_fault_injection(root, *c.plant, 1e6, rig.takes_unbalance);
  c.fault_injection_enabled = faults.enabled;
  c.faults = std::move(faults.faults);
  c.records = read_records_config(root);
  c.web = read_web_config(root);
  root.finish();
  return c;
}

}  // namespace ambd::daemon
