#include "web/status_json.hpp"

#include <cstdio>
#include <numbers>

#include "control/dsp/iso14839.hpp"
#include "daemon/records/event_log.hpp"
#include "daemon/rig/can_receiver.hpp"
#include "supervisor/reason.hpp"
#include "supervisor/state.hpp"
#include "web/bearing_planes.hpp"

namespace ambd::web {
namespace {

double to_us(double s) {
  return s * 1e6;
}

nlohmann::ordered_json per_axis(const control::AxisArray& v,
                                const std::vector<std::string>& axis_names) {
  nlohmann::ordered_json o = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < axis_names.size() && i < v.size(); ++i) o[axis_names[i]] = v[i];
  return o;
}

}  // namespace

nlohmann::ordered_json status_json(const StatusSnapshot& s,
                                   const std::vector<std::string>& axis_names) {
  const daemon::LoopStatus& l = s.loop;
  nlohmann::ordered_json j;
  j["state"] = supervisor::to_string(l.state);
  j["mode"] = supervisor::to_string(l.mode);
  j["coils_on"] = l.coils_on;
  j["speed_hz"] = l.speed_hz;
  // The notch's phase while compensating (scheduled or an override), else null.
  j["theta_deg"] = l.theta_valid ? nlohmann::ordered_json(l.theta_rad * 180.0 / std::numbers::pi)
                                 : nlohmann::ordered_json(nullptr);
  j["iso_zone"] = control::to_string(l.zone);  // the worst plane's
  j["displacement_fraction"] = l.displacement_fraction;
  nlohmann::ordered_json planes = nlohmann::ordered_json::array();
  const std::vector<BearingPlane> named = bearing_planes(axis_names);
  for (std::size_t p = 0; p < named.size(); ++p) {
    planes.push_back({{"plane", named[p].name},
                      {"x_axis", named[p].x_axis},
                      {"y_axis", named[p].y_axis},
                      {"iso_zone", control::to_string(l.plane_zone[p])},
                      {"displacement_fraction", l.plane_fraction[p]}});
  }
  j["planes"] = std::move(planes);
  j["alarms"] = l.alarms;
  j["latched_trip"] = supervisor::to_string(l.latched_trip);
  j["displacement_m"] = per_axis(l.displacement_m, axis_names);
  j["current_ref_A"] = per_axis(l.current_ref_A, axis_names);
  j["loop"] = {
      {"running", l.running},
      {"control_rate_hz", s.rate_hz},
      {"realtime", l.realtime},
      {"priority", l.priority},
      {"t_s", l.t_s},
      {"periods", l.periods},
      {"wakeup_latency_p50_us", to_us(l.latency_p50_s)},
      {"wakeup_latency_p99_us", to_us(l.latency_p99_s)},
      {"wakeup_latency_max_us", to_us(l.latency_max_s)},
      {"wakeup_latency_window",
       {{"seconds", l.latency_window_s},
        {"periods", l.latency_window_count},
        {"p50_us", to_us(l.latency_window_p50_s)},
        {"p99_us", to_us(l.latency_window_p99_s)},
        {"max_us", to_us(l.latency_window_max_s)}}},
      {"compute_mean_us", to_us(l.compute_mean_s)},
      {"compute_max_us", to_us(l.compute_max_s)},
      {"overruns", l.overruns},
  };
  j["loop_counters"] = {
      {"bad_samples", l.bad_samples},
      {"non_finite_commands", l.non_finite_commands},
      {"rig_errors", l.rig_errors},
      {"commands_taken", l.commands_taken},
      {"telemetry_dropped", l.telemetry_dropped},
      {"events_dropped", l.events_dropped},
      {"supervisor_events_dropped", l.supervisor_events_dropped},
      {"notices_coalesced", l.notices_coalesced},
      {"clock_errors", l.clock_errors},
      {"rig_deactivated", l.rig_deactivated},
  };
  // The rig's own view: its frames' verdicts and the hold (a frame-based rig; zeros on sim).
  const daemon::RigHealth& rig = l.rig;
  nlohmann::ordered_json verdicts = nlohmann::ordered_json::object();
  for (std::size_t v = 0; v < daemon::kRigFrameVerdicts; ++v) {
    verdicts[daemon::can::verdict_name(static_cast<daemon::can::Verdict>(v))] =
        rig.frame_verdicts[v];
  }
  j["rig"] = {
      {"pacing", l.pacing == daemon::Pacing::kRig ? "rig" : "timer"},
      {"why", l.rig_why != nullptr ? l.rig_why : ""},
      {"held_samples", l.held_samples},
      {"stale_reads", rig.stale_reads},
      {"amp_fault_axes", l.amp_fault_axes},
      {"frames", verdicts},
      {"frames_lost", rig.frames_lost},
      {"heartbeat_timeouts", rig.heartbeat_timeouts},
      {"emergencies", rig.emergencies},
      {"send_failures", rig.send_failures},
      {"unencodable_commands", rig.unencodable_commands},
      {"rig_state", rig.rig_state},
  };
  j["counters"] = daemon::to_json(s.counters);
  const daemon::RecordsHealth& r = s.records;
  j["records"] = {
      {"event_log_failing", r.event_log.failing},
      {"event_log_lines_lost", r.event_log.lines_lost},
      {"event_log_write_errors", r.event_log.write_errors},
      {"event_log_buffered_bytes", r.event_log.buffered_bytes},
      {"captures_written", r.captures_written},
      {"captures_dropped", r.captures_dropped},
      {"captures_failed", r.captures_failed},
  };
  j["runout"] = {{"calibrating", l.runout_calibrating}, {"table_valid", l.runout_valid}};
  // The live parameters in effect (params_api.hpp); an operator's theta while it holds.
  j["params_revision"] = l.params_revision;
  j["theta_override"] =
      l.theta_override
          ? nlohmann::ordered_json{{"active", true},
                                   {"theta_deg", l.theta_override_rad * 180.0 / std::numbers::pi},
                                   {"band_hz", {l.theta_override_low_hz, l.theta_override_high_hz}}}
          : nlohmann::ordered_json{{"active", false}};
  j["snapshot"] = {{"time", daemon::iso8601_utc(s.published)}, {"sequence", s.sequence}};
  return j;
}

}  // namespace ambd::web
