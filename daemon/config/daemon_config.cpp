#include "daemon/config/daemon_config.hpp"

#include <stdexcept>

#include "control/plant/unbalance_step.hpp"
#include "daemon/config/controller_factory.hpp"
#include "daemon/config/fault_config.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/plant_factory.hpp"
#include "daemon/config/plant_params.hpp"
#include "daemon/config/supervisor_config.hpp"
#include "supervisor/supervisor.hpp"

namespace ambd::daemon {
namespace {

using config::ObjectReader;

std::unique_ptr<control::Controller> read_controller(ObjectReader& root, std::size_t axes,
                                                     double period_s) {
  const nlohmann::json& value = root.raw("controller");
  if (value.is_string()) {
    const config::JsonSource src =
        config::load_json_file(resolve_config_path(root.source(), value.get<std::string>()));
    ObjectReader c(src, src.root, "");
    auto controller = config::make_controller(c, axes, period_s);
    c.finish();
    return controller;
  }
  if (!value.is_object()) root.fail("controller", "must be an object or the path of a file");
  ObjectReader c(root.source(), value, "/controller");
  auto controller = config::make_controller(c, axes, period_s);
  c.finish();
  return controller;
}

}  // namespace

DaemonConfig load_daemon_config(const std::string& path) {
  DaemonConfig c;
  c.file = path;
  const config::JsonSource src = config::load_json_file(path);
  ObjectReader root(src, src.root, "");
  (void)root.string("description", "");
  (void)root.choice("rig", {"sim"}, "sim");
  c.seed = static_cast<std::uint64_t>(root.integer("seed", 1, 0, 1L << 62));
  c.computation_delay_samples =
      static_cast<int>(root.integer("computation_delay_samples", 1, 0, 16));

  // rt first: the period is needed to build the plant and the controller.
  if (auto rt = root.optional_object("rt")) {
    c.loop.rate_hz = rt->number("rate_hz", c.loop.rate_hz, {100.0, 100000.0});
    c.loop.rt.priority = static_cast<int>(rt->integer("priority", c.loop.rt.priority, 1, 99));
    c.loop.rt.cpu = static_cast<int>(rt->integer("cpu", c.loop.rt.cpu, -1, 1023));
    c.loop.allow_non_realtime = rt->boolean("allow_non_realtime", false);
    rt->finish();
  }
  const double period_s = 1.0 / c.loop.rate_hz;

  ObjectReader plant_section = root.object("plant");
  c.plant = make_plant(plant_section, nullptr, c.seed, period_s);
  const double clearance_m = plant_param(plant_section, "clearance");
  const double amplifier_limit_A = plant_param(plant_section, "current_limit");

  c.controller = read_controller(root, c.plant->axes(), period_s);
  c.supervisor = config::read_supervisor_value(root, c.plant->axes(), clearance_m);
  try {
    const supervisor::Supervisor check(c.supervisor);
  } catch (const std::invalid_argument& e) {
    root.fail("supervisor", e.what());
  }

  c.loop.limiter.current_limit_A = amplifier_limit_A;
  if (auto lim = root.optional_object("limiter")) {
    c.loop.limiter.current_limit_A =
        lim->number("current_limit_A", amplifier_limit_A, config::kPositive);
    c.loop.limiter.slew_A_per_s =
        lim->number("slew_A_per_s", c.loop.limiter.slew_A_per_s, config::kPositive);
    lim->finish();
  }
  c.loop.sanity.max_displacement_m = 4.0 * clearance_m;
  if (auto san = root.optional_object("sanity")) {
    c.loop.sanity.max_displacement_m =
        san->number("max_displacement_m", c.loop.sanity.max_displacement_m, config::kPositive);
    c.loop.sanity.stuck_samples = static_cast<std::uint32_t>(
        san->integer("stuck_samples", c.loop.sanity.stuck_samples, 0, 1000000));
    san->finish();
  }
  if (auto rc = root.optional_object("runout_calibration")) {
    c.loop.runout.max_speed_hz =
        rc->number("max_speed_hz", c.loop.runout.max_speed_hz, {0.1, 100.0});
    rc->finish();
  }
  if (root.has("duration_s")) c.duration_s = root.number("duration_s", config::kPositive);
  if (auto fi = root.optional_object("fault_injection")) {
    c.fault_injection_enabled = fi->boolean("enabled", false);
    if (fi->has("faults")) {
      c.faults =
          config::read_faults(fi->array("faults"), c.plant->axis_names(), 1e6,
                              dynamic_cast<const plant::UnbalanceStep*>(c.plant.get()) != nullptr);
    }
    fi->finish();
  }
  c.records = read_records_config(root);
  root.finish();
  return c;
}

}  // namespace ambd::daemon
