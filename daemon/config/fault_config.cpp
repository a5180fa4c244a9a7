#include "daemon/config/fault_config.hpp"

#include <numbers>

namespace ambd::config {
namespace {

using daemon::FaultComponent;
using daemon::FaultKind;
using daemon::FaultSpec;

FaultComponent component_of(const std::string& name) {
  if (name == "displacement_sensor") return FaultComponent::kDisplacementSensor;
  if (name == "current_sensor") return FaultComponent::kCurrentSensor;
  if (name == "speed_signal") return FaultComponent::kSpeedSignal;
  if (name == "amplifier") return FaultComponent::kAmplifier;
  if (name == "unbalance") return FaultComponent::kUnbalance;
  return FaultComponent::kLoop;
}

FaultKind kind_of(const std::string& name) {
  if (name == "off") return FaultKind::kOff;
  if (name == "stuck") return FaultKind::kStuck;
  if (name == "garbage") return FaultKind::kGarbage;
  if (name == "noise") return FaultKind::kNoise;
  if (name == "delayed") return FaultKind::kDelayed;
  if (name == "intermittent") return FaultKind::kIntermittent;
  if (name == "saturation") return FaultKind::kSaturation;
  if (name == "step") return FaultKind::kStep;
  if (name == "overrun") return FaultKind::kOverrun;
  return FaultKind::kStall;
}

FaultSpec read_fault(ObjectReader r, std::span<const std::string> axis_names, double end_s,
                     bool unbalance_ok) {
  r.schema_section("fault");
  FaultSpec f;
  f.t_s = r.number("t_s", Range{0.0, end_s});
  if (r.has("duration_s")) f.duration_s = r.number("duration_s", Range{1e-6, 1e6});
  f.component =
      component_of(r.choice("component", {"displacement_sensor", "current_sensor", "speed_signal",
                                          "amplifier", "unbalance", "loop"}));
  f.kind = kind_of(r.choice("kind", {"off", "stuck", "garbage", "noise", "delayed", "intermittent",
                                     "saturation", "step", "overrun", "stall"}));
  const bool per_axis = f.component == FaultComponent::kDisplacementSensor ||
                        f.component == FaultComponent::kCurrentSensor ||
                        f.component == FaultComponent::kAmplifier;
  if (per_axis) {
    const std::string axis = r.string("axis");
    bool found = false;
    for (std::size_t i = 0; i < axis_names.size(); ++i) {
      if (axis_names[i] == axis) {
        f.axis = i;
        found = true;
      }
    }
    if (!found) r.fail("axis", "\"" + axis + "\" is not an axis of this plant");
  }
  switch (f.kind) {
    case FaultKind::kGarbage:
      if (r.has("value")) f.value = r.number("value", kPositive);
      break;
    case FaultKind::kNoise:
      f.sigma = r.number("sigma", kPositive);
      break;
    case FaultKind::kDelayed:
      f.delay_samples = static_cast<std::size_t>(
          r.integer("delay_samples", 1, static_cast<long>(daemon::kMaxFaultDelaySamples)));
      break;
    case FaultKind::kIntermittent:
      f.period_s = r.number("period_s", f.period_s, kPositive);
      f.duty = r.number("duty", f.duty, Range{1e-6, 1.0 - 1e-6});
      break;
    case FaultKind::kSaturation:
      f.limit_A = r.number("limit_A", kNonNegative);
      break;
    case FaultKind::kStep:
      f.eccentricity_m = r.number("eccentricity_m", Range{1e-9, 1e-3});
      f.phase_rad = r.number("phase_deg", 0.0, Range{-360.0, 360.0}) * std::numbers::pi / 180.0;
      if (!unbalance_ok) r.fail("component", "this plant cannot step its unbalance (model A can)");
      break;
    case FaultKind::kOverrun:
      f.extra_s = r.number("extra_s", Range{1e-7, 0.5});
      break;
    default:
      break;
  }
  if (const std::string p = daemon::fault_problem(f, axis_names.size()); !p.empty()) {
    r.fail("kind", p);
  }
  r.finish();
  return f;
}

}  // namespace

std::vector<FaultSpec> read_faults(const ArrayReader& faults,
                                   std::span<const std::string> axis_names, double end_s,
                                   bool unbalance_ok) {
  if (faults.size() > daemon::kMaxFaults) {
    faults.fail_here("at most " + std::to_string(daemon::kMaxFaults) + " faults");
  }
  std::vector<FaultSpec> out;
  for (std::size_t i = 0; i < faults.size(); ++i) {
    out.push_back(read_fault(faults.object(i), axis_names, end_s, unbalance_ok));
  }
  return out;
}

}  // namespace ambd::config
