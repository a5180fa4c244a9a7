#include "web/status_json.hpp"

#include <cstdio>

#include "control/dsp/iso14839.hpp"
#include "daemon/records/event_log.hpp"
#include "supervisor/reason.hpp"
#include "supervisor/state.hpp"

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

void metric(std::string& out, const char* name, const char* type, const char* help, double value,
            const std::string& labels = "") {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", value);
  out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n" +
         name + labels + " " + buf + "\n";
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
  j["iso_zone"] = control::to_string(l.zone);
  j["displacement_fraction"] = l.displacement_fraction;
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
  };
  j["counters"] = daemon::to_json(s.counters);
  j["runout"] = {{"calibrating", l.runout_calibrating}, {"table_valid", l.runout_valid}};
  j["snapshot"] = {{"time", daemon::iso8601_utc(s.published)}, {"sequence", s.sequence}};
  return j;
}

std::string metrics_text(const StatusSnapshot& s, std::size_t web_sessions,
                         std::size_t stream_clients) {
  const daemon::LoopStatus& l = s.loop;
  std::string out;
  out += "# HELP ambd_state The supervisor's state (1: the present one)\n# TYPE ambd_state gauge\n";
  for (std::size_t i = 0; i < supervisor::kStateCount; ++i) {
    const auto state = static_cast<supervisor::State>(i);
    out += "ambd_state{state=\"" + std::string(supervisor::to_string(state)) + "\"} " +
           (state == l.state ? "1" : "0") + "\n";
  }
  out +=
      "# HELP ambd_wakeup_latency_seconds The RT loop's wake-up latency over the run "
      "(quantile 1: the maximum)\n# TYPE ambd_wakeup_latency_seconds gauge\n";
  char buf[96];
  const std::pair<const char*, double> quantiles[] = {
      {"0.5", l.latency_p50_s}, {"0.99", l.latency_p99_s}, {"1", l.latency_max_s}};
  for (const auto& [q, v] : quantiles) {
    std::snprintf(buf, sizeof buf, "ambd_wakeup_latency_seconds{quantile=\"%s\"} %.9g\n", q, v);
    out += buf;
  }
  metric(out, "ambd_compute_max_seconds", "gauge", "The longest period's work so far",
         l.compute_max_s);
  metric(out, "ambd_periods_total", "counter", "Control periods run",
         static_cast<double>(l.periods));
  metric(out, "ambd_overruns_total", "counter", "Periods whose work ended past the next deadline",
         static_cast<double>(l.overruns));
  metric(out, "ambd_speed_hz", "gauge", "The measured rotor speed", l.speed_hz);
  metric(out, "ambd_coils_on", "gauge", "1 while the coils are energised", l.coils_on ? 1.0 : 0.0);
  metric(out, "ambd_bad_samples_total", "counter", "Samples the loop's sanity check refused",
         static_cast<double>(l.bad_samples));
  metric(out, "ambd_telemetry_dropped_total", "counter", "Telemetry records dropped (ring full)",
         static_cast<double>(l.telemetry_dropped));
  metric(out, "ambd_touchdowns_total", "counter", "Drops with the rotor up (all runs)",
         static_cast<double>(s.counters.touchdowns));
  metric(out, "ambd_trips_total", "counter", "Automatic trips (all runs)",
         static_cast<double>(s.counters.trips));
  metric(out, "ambd_levitations_total", "counter", "Levitations started (all runs)",
         static_cast<double>(s.counters.starts));
  metric(out, "ambd_levitated_seconds_total", "counter", "Time with the coils on (all runs)",
         s.counters.levitated_s);
  metric(out, "ambd_web_sessions", "gauge", "Open connections to the web API",
         static_cast<double>(web_sessions));
  metric(out, "ambd_web_stream_clients", "gauge", "WebSocket clients of /api/v1/stream",
         static_cast<double>(stream_clients));
  return out;
}

}  // namespace ambd::web
