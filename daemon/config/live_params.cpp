#include "daemon/config/live_params.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "control/controllers/adaptive_notch.hpp"
#include "control/controllers/compound_controller.hpp"
#include "control/controllers/pid.hpp"
#include "control/controllers/repetitive_controller.hpp"
#include "control/controllers/stiffness_compensation.hpp"

namespace ambd::config {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using Value = std::optional<double>;  // nothing: null

// One key's place in a LiveParams, beside its spec (the same order).
struct Access {
  Value (*get)(const LiveParams&);
  void (*set)(LiveParams&, Value);
};

const std::vector<LiveParamSpec> kSpecs = {
    {"pid.kp_A_per_m",
     "A/m",
     {-1e9, 1e9},
     true,
     false,
     LiveParamScope::kPid,
     "PID proportional gain; its sign sets the loop sign"},
    {"pid.ti_s",
     "s",
     {0.0, 1e6},
     true,
     false,
     LiveParamScope::kPid,
     "PID integral time (0: no integral action)"},
    {"pid.td_s",
     "s",
     {0.0, 10.0},
     true,
     false,
     LiveParamScope::kPid,
     "PID derivative time (0: no derivative action)"},
    {"pid.tf_s",
     "s",
     {0.0, 10.0},
     true,
     false,
     LiveParamScope::kPid,
     "PID derivative filter time constant"},
    {"pid.output_limit_A", "A", kPositive, true, true, LiveParamScope::kPid,
     "PID (and compound total) output limit; null: none"},
    {"repetitive.gain_A_per_A",
     "A/A",
     {0.0, 1.0},
     true,
     false,
     LiveParamScope::kCompound,
     "repetitive controller gain K_rc"},
    {"repetitive.forgetting",
     "1",
     {0.0, 0.999999},
     true,
     false,
     LiveParamScope::kCompound,
     "repetitive memory forgetting factor a_f"},
    {"notch.eps_rad_s", "rad/s", kNonNegative, true, false, LiveParamScope::kCompound,
     "adaptive notch convergence factor eps"},
    {"notch.theta_override_deg",
     "deg",
     {-360.0, 360.0},
     true,
     true,
     LiveParamScope::kCompound,
     "notch phase held against the theta schedule while the speed stays in its band; null: the "
     "schedule's"},
    {"notch.theta_override_band_hz",
     "Hz",
     {0.1, 1000.0},
     true,
     false,
     LiveParamScope::kCompound,
     "a theta override ends when the speed leaves the speed it was set at +- this"},
    {"stiffness_compensation.eps1", "1", kNonNegative, true, false, LiveParamScope::kCompound,
     "stiffness compensation gain eps1 (direct form: 1 exact; resonant form: rate in rad/s)"},
    {"limiter.current_limit_A", "A", kPositive, false, false, LiveParamScope::kLimiterOnly,
     "the loop's |current reference| limit per axis"},
    {"limiter.slew_A_per_s", "A/s", kPositive, false, false, LiveParamScope::kLimiterOnly,
     "the loop's current reference slew limit"},
};

Value finite_or_null(double v) {
  return std::isfinite(v) ? Value(v) : std::nullopt;
}

const Access kAccess[] = {
    {[](const LiveParams& p) -> Value { return p.gains.pid.kp_A_per_m; },
     [](LiveParams& p, Value v) { p.gains.pid.kp_A_per_m = *v; }},
    {[](const LiveParams& p) -> Value { return p.gains.pid.ti_s; },
     [](LiveParams& p, Value v) { p.gains.pid.ti_s = *v; }},
    {[](const LiveParams& p) -> Value { return p.gains.pid.td_s; },
     [](LiveParams& p, Value v) { p.gains.pid.td_s = *v; }},
    {[](const LiveParams& p) -> Value { return p.gains.pid.tf_s; },
     [](LiveParams& p, Value v) { p.gains.pid.tf_s = *v; }},
    {[](const LiveParams& p) { return finite_or_null(p.gains.pid.output_limit_A); },
     [](LiveParams& p, Value v) { p.gains.pid.output_limit_A = v.value_or(kInf); }},
    {[](const LiveParams& p) -> Value { return p.gains.rc_gain_A_per_A; },
     [](LiveParams& p, Value v) { p.gains.rc_gain_A_per_A = *v; }},
    {[](const LiveParams& p) -> Value { return p.gains.rc_forgetting; },
     [](LiveParams& p, Value v) { p.gains.rc_forgetting = *v; }},
    {[](const LiveParams& p) -> Value { return p.gains.notch_eps_rad_s; },
     [](LiveParams& p, Value v) { p.gains.notch_eps_rad_s = *v; }},
    {[](const LiveParams& p) { return p.theta_override_deg; },
     [](LiveParams& p, Value v) { p.theta_override_deg = v; }},
    {[](const LiveParams& p) -> Value { return p.theta_override_band_hz; },
     [](LiveParams& p, Value v) { p.theta_override_band_hz = *v; }},
    {[](const LiveParams& p) -> Value { return p.gains.gcm_eps1; },
     [](LiveParams& p, Value v) { p.gains.gcm_eps1 = *v; }},
    {[](const LiveParams& p) -> Value { return p.limiter.current_limit_A; },
     [](LiveParams& p, Value v) { p.limiter.current_limit_A = *v; }},
    {[](const LiveParams& p) -> Value { return p.limiter.slew_A_per_s; },
     [](LiveParams& p, Value v) { p.limiter.slew_A_per_s = *v; }},
};
static_assert(std::size(kAccess) == 13, "one accessor per spec");

bool offered(const LiveParamSpec& s, LiveParamScope scope) {
  return static_cast<int>(s.scope) <= static_cast<int>(scope);
}

std::string section_of(const std::string& key) {
  return key.substr(0, key.find('.'));
}
std::string name_of(const std::string& key) {
  return key.substr(key.find('.') + 1);
}

nlohmann::ordered_json json_of(Value v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

std::string range_text(const Range& r) {
  return "[" + (std::isfinite(r.min) ? format_number(r.min) : std::string("-inf")) + ", " +
         (std::isfinite(r.max) ? format_number(r.max) : std::string("inf")) + "]";
}

// Each part's own check on the whole set (the RT side refuses what these refuse).
void check_parts(const LiveParams& p) {
  if (p.scope == LiveParamScope::kLimiterOnly) return;
  if (auto why = control::pid_gains_problem(p.gains.pid, p.control_period_s); !why.empty()) {
    throw ParamError(422, "pid", "values", "pid: " + std::string(why));
  }
  if (p.scope != LiveParamScope::kCompound) return;
  control::AdaptiveNotchParams notch;
  notch.dt_s = p.control_period_s;
  notch.eps_rad_s = p.gains.notch_eps_rad_s;
  if (auto why = control::adaptive_notch_problem(notch); !why.empty()) {
    throw ParamError(422, "notch.eps_rad_s", "values", "notch: " + std::string(why));
  }
}

}  // namespace

const std::vector<LiveParamSpec>& live_param_specs() {
  return kSpecs;
}

const LiveParamSpec& live_param_spec(std::string_view key) {
  for (const LiveParamSpec& s : kSpecs) {
    if (s.key == key) return s;
  }
  throw std::out_of_range("no live parameter " + std::string(key));
}

LiveParams live_params_of(const control::Controller& controller,
                          const daemon::LimiterConfig& limiter, double control_period_s) {
  LiveParams p;
  p.control_period_s = control_period_s;
  p.limiter = limiter;
  if (const auto* t = dynamic_cast<const control::LiveTunable*>(&controller)) {
    p.gains = t->live_gains();
    p.scope = dynamic_cast<const control::CompoundController*>(&controller) != nullptr
                  ? LiveParamScope::kCompound
                  : LiveParamScope::kPid;
  }
  return p;
}

LiveParams patched(const LiveParams& base, const nlohmann::json& patch, bool levitated) {
  if (!patch.is_object()) {
    throw ParamError(400, "", "type", "the change must be a JSON object of sections");
  }
  LiveParams out = base;
  for (const auto& [section, keys] : patch.items()) {
    bool known = false;
    for (const LiveParamSpec& s : kSpecs) known = known || (section_of(s.key) == section);
    if (!known) throw ParamError(400, section, "unknown", "no such section: " + section);
    if (!keys.is_object()) {
      throw ParamError(400, section, "type", section + ": must be an object of keys");
    }
    for (const auto& [name, value] : keys.items()) {
      const std::string key = section + "." + name;
      std::size_t i = 0;
      while (i < kSpecs.size() && kSpecs[i].key != key) ++i;
      if (i == kSpecs.size()) throw ParamError(400, key, "unknown", "no such key: " + key);
      const LiveParamSpec& spec = kSpecs[i];
      if (!offered(spec, base.scope)) {
        throw ParamError(400, key, "unknown", key + ": this controller has no such parameter");
      }
      Value v;
      if (value.is_null()) {
        if (!spec.nullable) throw ParamError(400, key, "type", key + ": must be a number");
      } else if (!value.is_number()) {
        throw ParamError(400, key, "type",
                         key + ": must be a number" + (spec.nullable ? " or null" : ""));
      } else {
        v = value.get<double>();
        if (!std::isfinite(*v) || *v < spec.range.min || *v > spec.range.max) {
          throw ParamError(422, key, "range",
                           key + ": " + format_number(*v) + " is outside " +
                               range_text(spec.range) + " " + spec.unit);
        }
      }
      if (!spec.live && levitated && kAccess[i].get(base) != v) {
        throw ParamError(422, key, "levitated",
                         key + ": may not change while levitated (land first)");
      }
      kAccess[i].set(out, v);
    }
  }
  check_parts(out);
  return out;
}

nlohmann::ordered_json to_json(const LiveParams& p) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < kSpecs.size(); ++i) {
    if (!offered(kSpecs[i], p.scope)) continue;
    out[section_of(kSpecs[i].key)][name_of(kSpecs[i].key)] = json_of(kAccess[i].get(p));
  }
  return out;
}

nlohmann::ordered_json schema_json(LiveParamScope scope) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const LiveParamSpec& s : kSpecs) {
    if (!offered(s, scope)) continue;
    out.push_back({{"key", s.key},
                   {"unit", s.unit},
                   {"min", json_of(finite_or_null(s.range.min))},
                   {"max", json_of(finite_or_null(s.range.max))},
                   {"type", "number"},
                   {"live", s.live},
                   {"nullable", s.nullable},
                   {"doc", s.doc}});
  }
  return out;
}

nlohmann::ordered_json changed_json(const LiveParams& before, const LiveParams& after) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < kSpecs.size(); ++i) {
    if (!offered(kSpecs[i], after.scope)) continue;
    const Value a = kAccess[i].get(before);
    const Value b = kAccess[i].get(after);
    if (a != b) out.push_back({{"key", kSpecs[i].key}, {"old", json_of(a)}, {"new", json_of(b)}});
  }
  return out;
}

nlohmann::json persisted_patch(const nlohmann::json& patch) {
  nlohmann::json out = patch;
  if (out.contains("notch") && out["notch"].is_object()) {
    out["notch"].erase("theta_override_deg");
    if (out["notch"].empty()) out.erase("notch");
  }
  return out;
}

daemon::LoopParams loop_params(const LiveParams& p, std::uint64_t revision, double speed_hz) {
  daemon::LoopParams out;
  out.revision = revision;
  out.has_gains = p.scope != LiveParamScope::kLimiterOnly;
  out.gains = p.gains;
  out.limiter = p.limiter;
  if (p.theta_override_deg) {
    out.theta_override.active = true;
    out.theta_override.theta_rad = *p.theta_override_deg * std::numbers::pi / 180.0;
    out.theta_override.low_hz = speed_hz - p.theta_override_band_hz;
    out.theta_override.high_hz = speed_hz + p.theta_override_band_hz;
  }
  return out;
}

}  // namespace ambd::config
