#include "daemon/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "control/controllers/compensation_control.hpp"
#include "control/controllers/stiffness_identification_control.hpp"

#include "control/controllers/decoupled_lqr_controller.hpp"
#include "daemon/config/controller_factory.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/loop_sections.hpp"
#include "daemon/config/plant_factory.hpp"
#include "daemon/config/plant_params.hpp"
#include "daemon/config/supervisor_config.hpp"
#include "daemon/sim/sensitivity_measurement.hpp"
#include "supervisor/supervisor.hpp"

namespace ambd::sim {
namespace {

using config::ConfigError;
using config::kNonNegative;
using config::kPositive;
using config::ObjectReader;

// The signals a report records (simulator.cpp): sensed displacement and current reference per
// axis, then the plant's own.
bool has_signal(const plant::Plant& plant, const std::string& name) {
  for (const auto& a : plant.axis_names()) {
    if (name == a || name == "i_ref_" + a) return true;
  }
  for (const auto& n : plant.signal_names()) {
    if (name == n) return true;
  }
  return false;
}

}  // namespace

double Scenario::speed_hz_at(double t_s) const noexcept {
  if (speed_profile.empty()) return 0.0;
  if (t_s <= speed_profile.front().t_s) return speed_profile.front().hz;
  for (std::size_t i = 1; i < speed_profile.size(); ++i) {
    const SpeedPoint& a = speed_profile[i - 1];
    const SpeedPoint& b = speed_profile[i];
    if (t_s <= b.t_s) {
      if (b.t_s <= a.t_s) return b.hz;
      return a.hz + (b.hz - a.hz) * (t_s - a.t_s) / (b.t_s - a.t_s);
    }
  }
  return speed_profile.back().hz;
}

Scenario load_scenario(const std::string& path) {
  const config::JsonSource src = config::load_json_file(path);
  ObjectReader root(src, src.root, "");
  root.schema_section("scenario");
  Scenario s;
  s.path = path;
  s.name = root.string("name");
  s.description = root.string("description", "");
  s.duration_s = root.number("duration_s", config::Range{1e-3, 3600.0});
  s.seed = static_cast<std::uint64_t>(root.integer("seed", 0, 1L << 62));
  s.control_rate_hz = config::read_control_rate_hz(root);
  s.computation_delay_samples =
      static_cast<int>(root.integer("computation_delay_samples", 1, 0, 16));
  config::refuse_old_loop_keys(root);

  auto plant_section = root.object("plant");
  std::optional<ObjectReader> disturbances = root.optional_object("disturbances");
  s.plant = daemon::make_plant(plant_section, disturbances ? &*disturbances : nullptr, s.seed,
                               s.control_period_s());

  s.controller = config::read_controller_value(root, s.plant->axes(), s.control_period_s());

  // A controller that models the computation delay must model the one the loop has.
  if (const auto* d = dynamic_cast<const control::DecoupledLqrController*>(s.controller.get());
      d != nullptr && d->params().delay_samples != s.computation_delay_samples) {
    root.fail("controller", "the decoupled controller's delay_samples (" +
                                std::to_string(d->params().delay_samples) +
                                ") must equal computation_delay_samples (" +
                                std::to_string(s.computation_delay_samples) + ")");
  }

  if (root.has("speed_profile")) {
    auto points = root.array("speed_profile");
    for (std::size_t i = 0; i < points.size(); ++i) {
      ObjectReader p = points.object(i);
      SpeedPoint sp{p.number("t_s", kNonNegative), p.number("hz", config::Range{0.0, 5000.0})};
      p.finish();
      if (!s.speed_profile.empty() && sp.t_s < s.speed_profile.back().t_s) {
        points.fail(i, "t_s must not decrease along the profile");
      }
      s.speed_profile.push_back(sp);
    }
  }

  if (root.has("supervisor")) {
    const double clearance_m = daemon::plant_param(plant_section, "clearance");
    SupervisedSetup setup;
    setup.config = config::read_supervisor_value(root, s.plant->axes(), clearance_m,
                                                 config::rotor_accel_bound_m_per_s2(plant_section));
    try {
      const supervisor::Supervisor check(setup.config);
    } catch (const std::invalid_argument& e) {
      root.fail("supervisor", e.what());
    }
    setup.loop.rate_hz = s.control_rate_hz;
    config::read_limiter_and_sanity(root, daemon::plant_param(plant_section, "current_limit"),
                                    clearance_m, setup.loop);
    setup.motor_accel_hz_per_s = setup.config.speed.max_accel_hz_per_s;
    ObjectReader rig = root.object_or_empty("sim_rig");
    setup.motor_accel_hz_per_s =
        rig.number("motor_accel_hz_per_s", setup.motor_accel_hz_per_s, kNonNegative);
    rig.finish();
    s.supervised = std::move(setup);
  } else {
    for (const char* key : {"limiter", "sanity", "sim_rig"}) {
      if (root.has(key)) root.fail(key, "only with \"supervisor\" (a supervised run's loop)");
    }
  }

  if (root.has("commands")) {
    auto commands = root.array("commands");
    for (std::size_t i = 0; i < commands.size(); ++i) {
      s.commands.push_back(config::read_command(
          commands.object(i), *s.plant, s.duration_s,
          dynamic_cast<const control::CompensationControl*>(s.controller.get()),
          s.supervised.has_value()));
    }
    for (std::size_t i = 0; i < s.commands.size(); ++i) {
      if (s.commands[i].kind != config::CommandKind::kMeasureSensitivity) continue;
      const config::SensitivityRequest& q = s.commands[i].sensitivity;
      if (!(q.to_hz < 0.45 * s.control_rate_hz)) {
        commands.fail(i, "to_hz must be below 0.45 x the control rate (" +
                             config::format_number(0.45 * s.control_rate_hz) + " Hz)");
      }
      if (sensitivity_frequencies_hz(q).size() > daemon::kMaxExcitationFrequencies) {
        commands.fail(i, "more than " + std::to_string(daemon::kMaxExcitationFrequencies) +
                             " frequencies: fewer points_per_decade or a narrower range");
      }
      if (!s.model_plant) {
        // The design model: the same section without the rig's departures from it.
        nlohmann::json nominal = plant_section.value();
        nominal.erase("overrides");
        config::ObjectReader nominal_section(plant_section.source(), nominal,
                                             plant_section.pointer());
        s.model_plant = daemon::make_plant(nominal_section, nullptr, s.seed, s.control_period_s());
      }
    }
    std::stable_sort(
        s.commands.begin(), s.commands.end(),
        [](const config::TimedCommand& a, const config::TimedCommand& b) { return a.t_s < b.t_s; });
  }

  config::FaultInjection faults = config::read_fault_injection(root, *s.plant, s.duration_s);
  if (faults.enabled && !faults.faults.empty()) {
    if (!s.supervised) {
      root.fail("fault_injection",
                "faults need \"supervisor\" (they run through the daemon's loop)");
    }
    s.faults = std::move(faults.faults);
  }

  auto windows = root.array("windows");
  for (std::size_t i = 0; i < windows.size(); ++i) {
    ObjectReader w = windows.object(i);
    ReportWindow rw;
    rw.name = w.string("name");
    rw.from_s = w.number("from_s", config::Range{0.0, s.duration_s});
    rw.to_s = w.number("to_s", config::Range{0.0, s.duration_s});
    if (rw.to_s <= rw.from_s) w.fail("to_s", "must be greater than from_s");
    if (w.has("harmonics")) {
      auto h = w.array("harmonics");
      for (std::size_t k = 0; k < h.size(); ++k) {
        rw.harmonics.push_back(static_cast<int>(h.integer(k, 1, 50)));
      }
    }
    if (auto sr = w.optional_object("step_response")) {
      StepResponseSpec spec;
      spec.signal = sr->string("signal");
      if (!has_signal(*s.plant, spec.signal)) {
        sr->fail("signal", "\"" + spec.signal + "\" is not a signal of this plant");
      }
      spec.target = sr->number("target");
      spec.band = sr->number("band", spec.band, config::Range{1e-6, 1.0});
      sr->finish();
      rw.step_response = spec;
    }
    w.finish();
    for (const auto& other : s.windows) {
      if (other.name == rw.name) windows.fail(i, "window name \"" + rw.name + "\" is used twice");
    }
    s.windows.push_back(std::move(rw));
  }

  // A series of back-to-back windows "<name>_000", "<name>_001", ... of length_s each from
  // from_s to to_s: the evolution of the harmonics (convergence times) without listing them.
  if (root.has("window_series")) {
    auto series = root.array("window_series");
    for (std::size_t i = 0; i < series.size(); ++i) {
      ObjectReader w = series.object(i);
      const std::string name = w.string("name");
      const double from_s = w.number("from_s", config::Range{0.0, s.duration_s});
      const double to_s = w.number("to_s", config::Range{0.0, s.duration_s});
      const double length_s = w.number("length_s", config::Range{1e-3, s.duration_s});
      if (to_s <= from_s) w.fail("to_s", "must be greater than from_s");
      const auto count = static_cast<long>(std::floor((to_s - from_s) / length_s + 1e-9));
      if (count < 1 || count > 1000) w.fail("length_s", "must give 1 to 1000 windows");
      std::vector<int> orders;
      if (w.has("harmonics")) {
        auto h = w.array("harmonics");
        for (std::size_t k = 0; k < h.size(); ++k) {
          orders.push_back(static_cast<int>(h.integer(k, 1, 50)));
        }
      }
      w.finish();
      for (long k = 0; k < count; ++k) {
        char suffix[16];
        std::snprintf(suffix, sizeof suffix, "_%03ld", k);
        ReportWindow rw;
        rw.name = name + suffix;
        rw.from_s = from_s + static_cast<double>(k) * length_s;
        rw.to_s = rw.from_s + length_s;
        rw.harmonics = orders;
        for (const auto& other : s.windows) {
          if (other.name == rw.name)
            series.fail(i, "window name \"" + rw.name + "\" is used twice");
        }
        s.windows.push_back(std::move(rw));
      }
    }
  }
  root.finish();
  return s;
}

}  // namespace ambd::sim
