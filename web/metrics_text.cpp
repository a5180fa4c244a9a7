#include "web/metrics_text.hpp"

#include <array>
#include <cmath>
#include <cstdio>

#include "control/dsp/iso14839.hpp"
#include "daemon/rig/can_receiver.hpp"
#include "supervisor/reason.hpp"
#include "supervisor/state.hpp"
#include "web/bearing_planes.hpp"

namespace ambd::web {
namespace {

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

void family(std::string& out, const char* name, const char* type, const char* help) {
  out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
}

void sample(std::string& out, const std::string& name, double value,
            const std::string& labels = "") {
  out += name + (labels.empty() ? "" : "{" + labels + "}") + " " + number(value) + "\n";
}

void metric(std::string& out, const char* name, const char* type, const char* help, double value) {
  family(out, name, type, help);
  sample(out, name, value);
}

std::string label(const char* key, std::string_view value) {
  return std::string(key) + "=\"" + std::string(value) + "\"";
}

/// One sample per value of an enumeration, 1 for the present one.
template <typename Enum>
void one_hot(std::string& out, const char* name, const char* help, const char* key,
             std::size_t count, Enum present) {
  family(out, name, "gauge", help);
  for (std::size_t i = 0; i < count; ++i) {
    const auto e = static_cast<Enum>(i);
    sample(out, name, e == present ? 1.0 : 0.0, label(key, to_string(e)));
  }
}

using control::to_string;
using supervisor::to_string;

// The harmonic levels, one family per unit (a family's samples must be comparable: metres,
// amperes and newtons do not add), each sample one signal's axis and order; an unmeasured
// one (NaN: rotor standing, too few revolutions) is left out.
void harmonic_families(std::string& out, const HarmonicLevels* h,
                       const std::vector<std::string>& axis_names) {
  struct Family {
    const char* name;
    const char* signal;
    const char* help;
  };
  constexpr std::array<Family, 3> families{{
      {"ambd_harmonic_displacement_meters", "displacement",
       "Peak amplitude of the rotor-speed harmonic (order) of the sensed displacement per axis"},
      {"ambd_harmonic_current_amperes", "current",
       "Peak amplitude of the rotor-speed harmonic (order) of the measured coil current per axis"},
      {"ambd_harmonic_force_newtons", "force",
       "Peak amplitude of the rotor-speed harmonic (order) of the bearing force per axis "
       "(source: the sim plant's own, or the design estimate k_x x + k_i i)"},
  }};
  for (const Family& f : families) {
    family(out, f.name, "gauge", f.help);
    if (h == nullptr) continue;
    for (const HarmonicSignalLevels& levels : h->signals) {
      if (levels.signal != f.signal) continue;
      for (std::size_t a = 0; a < levels.amplitude.size() && a < axis_names.size(); ++a) {
        for (std::size_t k = 0; k < kHarmonicOrders.size(); ++k) {
          const double v = levels.amplitude[a][k];
          if (!std::isfinite(v)) continue;
          // Appended piece by piece: g++ 12 at -O3 sees a false -Wrestrict in "," + string.
          std::string labels = label("axis", axis_names[a]);
          labels += ',';
          labels += label("order", std::to_string(kHarmonicOrders[k]));
          if (!levels.force_source.empty()) {
            labels += ',';
            labels += label("source", levels.force_source);
          }
          sample(out, f.name, v, labels);
        }
      }
    }
  }
  family(out, "ambd_harmonic_speed_hz", "gauge",
         "The mean measured rotor speed over the harmonics' window");
  if (h != nullptr) sample(out, "ambd_harmonic_speed_hz", h->speed_hz);
  family(out, "ambd_harmonic_window_seconds", "gauge", "The window the harmonic levels analyse");
  if (h != nullptr) sample(out, "ambd_harmonic_window_seconds", h->window_s);
}

}  // namespace

std::string metrics_text(const StatusSnapshot& s, const std::vector<std::string>& axis_names,
                         std::size_t web_sessions, std::size_t stream_clients,
                         const ResponseCounts& responses, const HarmonicLevels* harmonics) {
  const daemon::LoopStatus& l = s.loop;
  std::string out;
  one_hot(out, "ambd_state", "The supervisor's state (1: the present one)", "state",
          supervisor::kStateCount, l.state);
  one_hot(out, "ambd_mode", "The controller's mode (1: the present one)", "mode", 3, l.mode);
  one_hot(out, "ambd_iso_zone",
          "ISO 14839-2 displacement zone of the worst bearing plane (1: present)", "zone", 4,
          l.zone);
  metric(out, "ambd_displacement_clearance_ratio", "gauge",
         "The worst bearing plane's peak displacement as a fraction of the clearance",
         l.displacement_fraction);
  const std::vector<BearingPlane> planes = bearing_planes(axis_names);
  family(out, "ambd_plane_iso_zone", "gauge",
         "ISO 14839-2 displacement zone per bearing plane (1: the present one)");
  for (std::size_t p = 0; p < planes.size(); ++p) {
    for (std::size_t z = 0; z < 4; ++z) {
      const auto zone = static_cast<control::IsoZone>(z);
      sample(out, "ambd_plane_iso_zone", zone == l.plane_zone[p] ? 1.0 : 0.0,
             label("plane", planes[p].name) + "," + label("zone", to_string(zone)));
    }
  }
  family(out, "ambd_plane_displacement_clearance_ratio", "gauge",
         "Peak displacement per bearing plane (orbit radius over the zones' window) / clearance");
  for (std::size_t p = 0; p < planes.size(); ++p) {
    sample(out, "ambd_plane_displacement_clearance_ratio", l.plane_fraction[p],
           label("plane", planes[p].name));
  }
  family(out, "ambd_displacement_meters", "gauge", "Rotor displacement per axis (newest sample)");
  for (std::size_t a = 0; a < axis_names.size() && a < l.displacement_m.size(); ++a) {
    sample(out, "ambd_displacement_meters", l.displacement_m[a], label("axis", axis_names[a]));
  }
  family(out, "ambd_current_reference_amperes", "gauge", "Coil current reference per axis");
  for (std::size_t a = 0; a < axis_names.size() && a < l.current_ref_A.size(); ++a) {
    sample(out, "ambd_current_reference_amperes", l.current_ref_A[a], label("axis", axis_names[a]));
  }
  metric(out, "ambd_alarms", "gauge", "The supervisor's alarm bits (docs/supervisor.md)",
         static_cast<double>(l.alarms));
  metric(out, "ambd_speed_hz", "gauge", "The measured rotor speed", l.speed_hz);
  metric(out, "ambd_coils_on", "gauge", "1 while the coils are energised", l.coils_on ? 1.0 : 0.0);
  metric(out, "ambd_loop_running", "gauge", "1 while the RT loop runs its periods",
         l.running ? 1.0 : 0.0);
  metric(out, "ambd_loop_realtime", "gauge", "1 if SCHED_FIFO, mlockall and affinity were granted",
         l.realtime ? 1.0 : 0.0);
  metric(out, "ambd_control_rate_hz", "gauge", "The loop's configured rate", s.rate_hz);

  // Wake-up latency: the histogram (the buckets a lab aggregates over rigs), and the loop's
  // own percentiles over the run at its 1 us resolution (gauges: promtool's lint keeps the
  // quantile label for summaries).
  const char* h = "ambd_wakeup_latency_seconds";
  family(out, h, "histogram",
         "The RT loop's wake-up latency (actual wake-up - deadline) per period");
  for (std::size_t k = 0; k < daemon::kLatencyBucketBounds_us.size(); ++k) {
    sample(out, std::string(h) + "_bucket", static_cast<double>(l.latency_below[k]),
           label("le", number(static_cast<double>(daemon::kLatencyBucketBounds_us[k]) * 1e-6)));
  }
  sample(out, std::string(h) + "_bucket", static_cast<double>(l.latency_count),
         label("le", "+Inf"));
  sample(out, std::string(h) + "_sum", l.latency_sum_s);
  sample(out, std::string(h) + "_count", static_cast<double>(l.latency_count));
  metric(out, "ambd_wakeup_latency_p50_seconds", "gauge",
         "The RT loop's median wake-up latency over the run", l.latency_p50_s);
  metric(out, "ambd_wakeup_latency_p99_seconds", "gauge",
         "The RT loop's 99th-percentile wake-up latency over the run", l.latency_p99_s);
  metric(out, "ambd_wakeup_latency_max_seconds", "gauge",
         "The RT loop's longest wake-up latency over the run", l.latency_max_s);
  metric(out, "ambd_wakeup_latency_window_p50_seconds", "gauge",
         "The RT loop's median wake-up latency over the last 10 s", l.latency_window_p50_s);
  metric(out, "ambd_wakeup_latency_window_p99_seconds", "gauge",
         "The RT loop's 99th-percentile wake-up latency over the last 10 s",
         l.latency_window_p99_s);
  metric(out, "ambd_wakeup_latency_window_max_seconds", "gauge",
         "The RT loop's longest wake-up latency over the last 10 s (to the 1 us bin)",
         l.latency_window_max_s);
  metric(out, "ambd_compute_mean_seconds", "gauge", "A period's mean work (wake-up to rig write)",
         l.compute_mean_s);
  metric(out, "ambd_compute_max_seconds", "gauge", "The longest period's work so far",
         l.compute_max_s);
  metric(out, "ambd_periods_total", "counter", "Control periods run",
         static_cast<double>(l.periods));
  metric(out, "ambd_overruns_total", "counter", "Periods whose work ended past the next deadline",
         static_cast<double>(l.overruns));
  metric(out, "ambd_bad_samples_total", "counter", "Samples the loop's sanity check refused",
         static_cast<double>(l.bad_samples));
  metric(out, "ambd_non_finite_commands_total", "counter",
         "Controller outputs that were not finite (never sent to the rig)",
         static_cast<double>(l.non_finite_commands));
  metric(out, "ambd_rig_errors_total", "counter", "Rig reads or writes that failed",
         static_cast<double>(l.rig_errors));
  metric(out, "ambd_commands_taken_total", "counter", "Operator commands the loop took",
         static_cast<double>(l.commands_taken));
  metric(out, "ambd_telemetry_dropped_total", "counter", "Telemetry records dropped (ring full)",
         static_cast<double>(l.telemetry_dropped));
  metric(out, "ambd_events_dropped_total", "counter", "Loop events dropped (queue full)",
         static_cast<double>(l.events_dropped));
  metric(out, "ambd_supervisor_events_dropped_total", "counter",
         "Supervisor events beyond its per-period list",
         static_cast<double>(l.supervisor_events_dropped));
  metric(out, "ambd_notices_coalesced_total", "counter",
         "Loop notices folded into a later one of their kind",
         static_cast<double>(l.notices_coalesced));
  metric(out, "ambd_clock_errors_total", "counter", "clock_nanosleep failures (not EINTR)",
         static_cast<double>(l.clock_errors));
  metric(out, "ambd_rig_deactivated", "gauge", "The rig has shut itself off (1), latched",
         l.rig_deactivated ? 1.0 : 0.0);
  // The rig's frames (a frame-based rig: the CAN rig; zeros on the sim rig).
  family(out, "ambd_rig_frames_total", "counter", "Frames from the rig, by the receiver's verdict");
  for (std::size_t v = 0; v < daemon::kRigFrameVerdicts; ++v) {
    sample(out, "ambd_rig_frames_total", static_cast<double>(l.rig.frame_verdicts[v]),
           label("verdict", daemon::can::verdict_name(static_cast<daemon::can::Verdict>(v))));
  }
  metric(out, "ambd_rig_frames_lost_total", "counter",
         "Frames lost in the gaps the sequence counters showed",
         static_cast<double>(l.rig.frames_lost));
  metric(out, "ambd_rig_held_samples_total", "counter",
         "Periods with no new sample, the last one held", static_cast<double>(l.held_samples));
  metric(out, "ambd_rig_stale_reads_total", "counter",
         "Periods past the hold: the sample reported stale",
         static_cast<double>(l.rig.stale_reads));
  metric(out, "ambd_rig_heartbeat_timeouts_total", "counter",
         "Times the rig's status frame stopped", static_cast<double>(l.rig.heartbeat_timeouts));
  metric(out, "ambd_rig_emergencies_total", "counter",
         "Emergency frames from the rig (it went safe by itself)",
         static_cast<double>(l.rig.emergencies));
  metric(out, "ambd_rig_amp_fault_axes", "gauge",
         "The rig's amplifier faults in the last sample (bit a for axis a)",
         static_cast<double>(l.amp_fault_axes));
  metric(out, "ambd_runout_table_valid", "gauge", "1 if the controller has a runout table",
         l.runout_valid ? 1.0 : 0.0);

  const daemon::RecordsHealth& r = s.records;
  metric(out, "ambd_event_log_failing", "gauge",
         "1 while the event log's writes fail (ENOSPC, EIO): its lines wait in a bounded buffer",
         r.event_log.failing ? 1.0 : 0.0);
  metric(out, "ambd_event_log_lines_lost_total", "counter",
         "Event-log lines dropped: the buffer was full while the disk refused them",
         static_cast<double>(r.event_log.lines_lost));
  metric(out, "ambd_event_log_write_errors_total", "counter",
         "Event-log write(2) and fsync(2) calls that failed",
         static_cast<double>(r.event_log.write_errors));
  metric(out, "ambd_trip_captures_written_total", "counter", "Trip captures written (this run)",
         static_cast<double>(r.captures_written));
  metric(out, "ambd_trip_captures_dropped_total", "counter",
         "Trip captures dropped: the writer's queue was full",
         static_cast<double>(r.captures_dropped));
  metric(out, "ambd_trip_captures_failed_total", "counter", "Trip captures whose write failed",
         static_cast<double>(r.captures_failed));

  metric(out, "ambd_touchdowns_total", "counter", "Drops with the rotor up (all runs)",
         static_cast<double>(s.counters.touchdowns));
  metric(out, "ambd_trips_total", "counter", "Automatic trips (all runs)",
         static_cast<double>(s.counters.trips));
  metric(out, "ambd_levitations_total", "counter", "Levitations started (all runs)",
         static_cast<double>(s.counters.starts));
  metric(out, "ambd_landings_total", "counter", "Landing ramps completed (all runs)",
         static_cast<double>(s.counters.landings));
  metric(out, "ambd_levitated_seconds_total", "counter", "Time with the coils on (all runs)",
         s.counters.levitated_s);

  harmonic_families(out, harmonics, axis_names);

  metric(out, "ambd_web_sessions", "gauge", "Open connections to the web API",
         static_cast<double>(web_sessions));
  metric(out, "ambd_web_stream_clients", "gauge", "WebSocket clients of /api/v1/stream",
         static_cast<double>(stream_clients));
  family(out, "ambd_web_responses_total", "counter",
         "The API's answers by status code (code \"other\": any code not listed)");
  for (std::size_t k = 0; k <= ResponseCounts::kCodes.size(); ++k) {
    sample(
        out, "ambd_web_responses_total", static_cast<double>(responses.at(k)),
        label("code", k < ResponseCounts::kCodes.size() ? std::to_string(ResponseCounts::kCodes[k])
                                                        : std::string("other")));
  }
  metric(out, "ambd_status_publications_total", "counter",
         "Status snapshots the main thread has published (moves while the daemon drains)",
         static_cast<double>(s.sequence));
  return out;
}

}  // namespace ambd::web
