#include "daemon/config/timed_command.hpp"

#include <algorithm>
#include <string>

#include "daemon/config/live_params.hpp"

namespace ambd::config {
namespace {

std::size_t axis_index(ObjectReader& r, const plant::Plant& plant) {
  const std::string name = r.string("axis");
  const auto names = plant.axis_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "\"" : ", \"") + n + "\"";
  r.fail("axis", "must be one of this plant's axes " + list + ", got \"" + name + "\"");
}

SensitivityRequest read_sensitivity_request(ObjectReader& r, const plant::Plant& plant) {
  SensitivityRequest q;
  const auto names = plant.axis_names();
  if (r.has("axes")) {
    const nlohmann::json& axes = r.raw("axes");
    if (!axes.is_array() || axes.empty()) r.fail("axes", "must be a list of axis names");
    for (const nlohmann::json& a : axes) {
      const auto it =
          a.is_string() ? std::find(names.begin(), names.end(), a.get<std::string>()) : names.end();
      if (it == names.end()) r.fail("axes", a.dump() + " is not an axis of this plant");
      q.axis_mask |= 1U << static_cast<unsigned>(it - names.begin());
    }
  } else {
    q.axis_mask = (1U << names.size()) - 1U;
  }
  q.from_hz = r.number("from_hz", q.from_hz, config::Range{0.1, 5000.0});
  q.to_hz = r.number("to_hz", q.to_hz, config::Range{0.1, 5000.0});
  if (!(q.to_hz > q.from_hz)) r.fail("to_hz", "must be above from_hz");
  q.points_per_decade =
      r.number("points_per_decade", q.points_per_decade, config::Range{1.0, 200.0});
  q.amplitude_m = r.number("amplitude_m", q.amplitude_m, kPositive);
  control::SteppedSineSettings& s = q.settings;
  s.settle_periods = r.number("settle_periods", s.settle_periods, config::Range{0.0, 1000.0});
  s.settle_min_s = r.number("settle_min_s", s.settle_min_s, config::Range{0.0, 10.0});
  s.block_periods =
      static_cast<std::uint32_t>(r.integer("block_periods", s.block_periods, 1, 10000));
  s.block_min_s = r.number("block_min_s", s.block_min_s, config::Range{0.0, 10.0});
  s.blocks = static_cast<std::uint32_t>(
      r.integer("blocks", s.blocks, 2, static_cast<long>(control::kMaxSineBlocks)));
  return q;
}

}  // namespace

TimedCommand read_command(ObjectReader r, const plant::Plant& plant, double duration_s,
                          const control::CompensationControl* compensation, bool supervised) {
  r.schema_section("command");
  TimedCommand c;
  c.t_s = r.number("t_s", config::Range{0.0, duration_s});
  c.name = r.choice("command",
                    {"levitate", "land", "reference", "reference_sine", "enable_compensation",
                     "disable_compensation", "calibrate_runout", "set_notch_theta", "set_speed",
                     "reset", "identify_stiffness", "set_params", "measure_sensitivity"});
  const bool operator_only = c.name == "set_speed" || c.name == "reset" || c.name == "set_params" ||
                             c.name == "measure_sensitivity";
  const bool unsupervised_only = c.name == "reference" || c.name == "reference_sine" ||
                                 c.name == "set_notch_theta" || c.name == "identify_stiffness";
  if (operator_only && !supervised) {
    r.fail("command", "\"" + c.name + "\" is an operator command: needs \"supervisor\"");
  }
  if (unsupervised_only && supervised) {
    r.fail("command", "\"" + c.name +
                          "\" is not available with a supervisor (it owns the reference, the "
                          "controller's modes and theta: give it a schedule file instead)");
  }
  if (c.name == "set_speed") {
    c.kind = CommandKind::kSetSpeed;
    c.speed_hz = r.number("speed_hz", config::Range{0.0, 5000.0});
  } else if (c.name == "reset") {
    c.kind = CommandKind::kReset;
  } else if (c.name == "measure_sensitivity") {
    c.kind = CommandKind::kMeasureSensitivity;
    c.sensitivity = read_sensitivity_request(r, plant);
  } else if (c.name == "set_params") {
    // The keys here; their values against the running set when the command is due.
    c.kind = CommandKind::kSetParams;
    c.params = r.raw("params");
    if (!c.params.is_object() || c.params.empty()) {
      r.fail("params", "must be an object of sections of live parameters (docs/daemon.md)");
    }
    for (const auto& [section, keys] : c.params.items()) {
      if (!keys.is_object()) r.fail("params", section + ": must be an object of keys");
      for (const auto& [name, value] : keys.items()) {
        const std::string key = section + "." + name;
        const LiveParamSpec* spec = nullptr;
        for (const LiveParamSpec& s : live_param_specs()) {
          if (s.key == key) spec = &s;
        }
        if (spec == nullptr) r.fail("params", "no live parameter " + key);
        if (spec->type == ParamType::kBoolean) {
          if (!value.is_boolean()) r.fail("params", key + ": must be true or false");
        } else if (!value.is_number() && !value.is_null()) {
          r.fail("params", key + ": must be a number");
        }
      }
    }
    c.why = r.string("why", "");
  } else if (supervised && (c.name == "levitate" || c.name == "land")) {
    // The supervisor's config has the ramps.
    c.kind = c.name == "levitate" ? CommandKind::kLevitate : CommandKind::kLand;
  } else if (c.name == "identify_stiffness") {
    const auto* identification =
        dynamic_cast<const control::StiffnessIdentificationControl*>(compensation);
    if (identification == nullptr) {
      r.fail("command", "needs a controller with stiffness identification (kind \"compound\")");
    }
    c.kind = CommandKind::kIdentifyStiffness;
    control::StiffnessIdentificationRequest& q = c.identification;
    if (r.has("frequencies_hz")) {
      auto f = r.array("frequencies_hz");
      if (f.size() < 2 || f.size() > control::kMaxTestFrequencies) {
        f.fail_here("needs 2 to 4 test frequencies");
      }
      q.signal.frequency_count = f.size();
      for (std::size_t i = 0; i < f.size(); ++i)
        q.signal.frequencies_hz[i] = f.number(i, kPositive);
    }
    q.signal.amplitude_A = r.number("amplitude_A", q.signal.amplitude_A, kPositive);
    q.signal.settle_s = r.number("settle_s", q.signal.settle_s, kNonNegative);
    q.signal.window_s = r.number("window_s", q.signal.window_s, kPositive);
    q.signal.taper_s = r.number("taper_s", q.signal.taper_s, kNonNegative);
    q.signal.max_phase_residual_rad =
        r.number("max_phase_residual_deg",
                 q.signal.max_phase_residual_rad * 180.0 / std::numbers::pi, kPositive) *
        std::numbers::pi / 180.0;
    q.adopt = r.boolean("adopt", q.adopt);
    q.max_deviation = r.number("max_deviation", q.max_deviation, kNonNegative);
    if (const std::string_view why = identification->stiffness_identification_problem(q);
        !why.empty()) {
      r.fail("command", "identify_stiffness: " + std::string(why));
    }
  } else if (c.name == "enable_compensation" || c.name == "disable_compensation" ||
             c.name == "calibrate_runout" || c.name == "set_notch_theta") {
    if (compensation == nullptr) {
      r.fail("command", "needs a controller with harmonic compensation (kind \"compound\")");
    }
    if (c.name == "enable_compensation") {
      c.kind = CommandKind::kEnableCompensation;
    } else if (c.name == "disable_compensation") {
      c.kind = CommandKind::kDisableCompensation;
    } else if (c.name == "calibrate_runout") {
      c.kind = CommandKind::kCalibrateRunout;
      c.duration_s = r.number("duration_s", config::Range{1e-3, 600.0});
    } else {
      c.kind = CommandKind::kSetNotchTheta;
      constexpr config::Range kTurn{-360.0, 360.0};
      if (r.has("theta_deg")) c.theta_rad = r.number("theta_deg", kTurn) * std::numbers::pi / 180.0;
      if (r.has("conical_theta_deg")) {
        if (!compensation->has_conical_notch()) {
          r.fail("conical_theta_deg", "needs a controller with a modal notch (two bearing planes)");
        }
        c.conical_theta_rad = r.number("conical_theta_deg", kTurn) * std::numbers::pi / 180.0;
      }
      if (!c.theta_rad && !c.conical_theta_rad) {
        r.fail("command", "set_notch_theta needs theta_deg, conical_theta_deg or both");
      }
    }
  } else if (c.name == "levitate" || c.name == "land") {
    c.kind = c.name == "levitate" ? CommandKind::kLevitate : CommandKind::kLand;
    c.ramp_s = r.number("ramp_s", 0.2, config::Range{0.0, 60.0});
  } else if (c.name == "reference") {
    c.kind = CommandKind::kReference;
    c.axis = axis_index(r, plant);
    c.value_m = r.number("value_m", config::Range{-1e-2, 1e-2});
  } else {
    c.kind = CommandKind::kReferenceSine;
    c.axis = axis_index(r, plant);
    c.amplitude_m = r.number("amplitude_m", config::Range{0.0, 1e-2});
    c.frequency_hz = r.number("frequency_hz", config::Range{0.0, 5000.0});
  }
  r.finish();
  return c;
}

}  // namespace ambd::config
