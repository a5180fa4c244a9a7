#pragma once
// The real-time loop: one thread, one control period after another (ARCHITECTURE.md, "One
// control period"):
//   rig.read -> sanity -> supervisor.update -> controller (per the decision's mode) ->
//   limiter (current limit, slew limit, NaN guard) -> rig.write -> telemetry push
// The runout calibration is the loop's own command (the supervisor's table has no row for it):
// accepted only while levitated at a slow roll, it holds the speed and the compensation off
// until it ends, and is dropped if the supervisor leaves levitated.
// It talks to the rest of the daemon only through its channels: operator commands in (a
// CommandQueue, at most one per period), events and telemetry out (SPSC rings that drop and
// count when full), and a status snapshot out (a ParamMailbox the RT side writes), so nothing
// a non-RT thread does can hold the loop up.
#include <array>
#include <atomic>
#include <cstdint>

#include "control/controllers/compensation_control.hpp"
#include "control/controllers/controller.hpp"
#include "daemon/rig/rig.hpp"
#include "daemon/rt/event_queue.hpp"
#include "daemon/rt/excitation.hpp"
#include "daemon/rt/latency_histogram.hpp"
#include "daemon/rt/loop_params.hpp"
#include "daemon/rt/param_mailbox.hpp"
#include "daemon/rt/rt_setup.hpp"
#include "daemon/rt/spsc_ring.hpp"
#include "supervisor/supervisor.hpp"

namespace ambd::daemon {

struct SanityConfig {
  /// A sensed displacement beyond this is out of the sensor's range: the sample is bad.
  double max_displacement_m = 1e-3;
  /// A displacement reading repeated bit for bit this many periods in a row is a frozen
  /// sensor (a live probe's noise never repeats that long); 0: not checked.
  std::uint32_t stuck_samples = 100;
};

/// The slow-roll runout calibration the loop runs on an operator's calibrate_runout
/// (docs/daemon.md, "Runout calibration").
struct RunoutCalibrationConfig {
  /// A calibration is accepted only at a slow roll: speed in (0, this] [Hz], where the
  /// unbalance force is negligible (runout_calibration.hpp).
  double max_speed_hz = 10.0;
};

struct LoopConfig {
  double rate_hz = 10000.0;
  RtSetupRequest rt{};
  LimiterConfig limiter{};
  SanityConfig sanity{};
  /// Let a real rig (backend other than "sim") levitate without real-time scheduling
  /// (daemon/rt/realtime_policy.hpp). Off: such a levitate is refused with Reason::kNotRealtime.
  bool allow_non_realtime = false;
  RunoutCalibrationConfig runout{};
  /// The excitation test's amplitude limits (excitation.hpp).
  ExcitationLimits excitation{};
  /// What clocks the periods (rig.hpp): the loop's timer, or the rig's sensor frames (a rig
  /// that can_pace()); with kRig a period whose frame has not come by half a period past its
  /// due time runs on the held sample.
  Pacing pacing = Pacing::kTimer;
};

/// One period as the telemetry thread sees it.
struct TelemetryRecord {
  double t_s = 0.0;
  std::uint64_t seq = 0;
  control::Measurement measurement{};
  control::AxisArray current_ref_A{};
  control::AxisArray plant_force_N{};  ///< the rig's own force, if has_plant_force (RigSample)
  bool has_plant_force = false;
  supervisor::State state = supervisor::State::kIdle;
  supervisor::ControllerMode mode = supervisor::ControllerMode::kOff;
};
inline constexpr std::size_t kTelemetryCapacity = 8192;
using TelemetryRing = SpscRing<TelemetryRecord, kTelemetryCapacity>;

/// What non-RT readers (logs, the web status endpoint) see of the loop: a snapshot the RT
/// thread publishes every 10 ms and when it stops. Trivially copyable.
struct LoopStatus {
  bool running = false;   ///< the loop thread is in its periods
  bool realtime = false;  ///< SCHED_FIFO + mlockall + affinity all granted
  int priority = 0;       ///< SCHED_FIFO priority (0: SCHED_OTHER)
  double t_s = 0.0;
  /// CLOCK_MONOTONIC [s] at loop time 0 (set before the first period; 0 until then), so
  /// non-RT code can put a wall-clock time on a loop time.
  double clock_origin_s = 0.0;
  std::uint64_t periods = 0;
  supervisor::State state = supervisor::State::kIdle;
  supervisor::ControllerMode mode = supervisor::ControllerMode::kOff;
  bool coils_on = false;
  control::IsoZone zone = control::IsoZone::kA;
  double displacement_fraction = 0.0;
  /// Per bearing plane (Decision::plane_zone, plane_fraction): zone is their worst.
  std::array<control::IsoZone, supervisor::kMaxPlanes> plane_zone{};
  std::array<double, supervisor::kMaxPlanes> plane_fraction{};
  std::uint32_t alarms = 0;
  supervisor::Reason latched_trip = supervisor::Reason::kNone;
  control::AxisArray displacement_m{};
  control::AxisArray current_ref_A{};
  double speed_hz = 0.0;
  // Timing, over the whole run. The RT thread fills the O(1) figures (max, mean, count, sum);
  // the percentiles, the buckets and the window figures are the reader's (LatencyReader, on
  // the main thread, from latency_histogram()): 0 in what the RT thread publishes.
  double latency_p50_s = 0.0;  ///< wake-up latency: actual wake-up - deadline
  double latency_p99_s = 0.0;
  double latency_max_s = 0.0;
  double compute_mean_s = 0.0;  ///< wake-up to rig.write done
  double compute_max_s = 0.0;
  std::uint64_t overruns = 0;  ///< periods whose work ended past the next deadline
  /// Periods whose wake-up latency was below each of kLatencyBucketBounds_us (cumulative),
  /// all periods timed, and their latencies' sum: a histogram for /metrics.
  std::array<std::uint64_t, kLatencyBucketBounds_us.size()> latency_below{};
  std::uint64_t latency_count = 0;
  double latency_sum_s = 0.0;
  /// The wake-up latency over the last LatencyReader::kWindow_s (shorter early in a run):
  /// the window's length, its percentiles, its maximum (to the 1 us bin) and its periods.
  double latency_window_s = 0.0;
  double latency_window_p50_s = 0.0;
  double latency_window_p99_s = 0.0;
  double latency_window_max_s = 0.0;
  std::uint64_t latency_window_count = 0;
  // Channel and guard counters.
  std::uint64_t bad_samples = 0;
  std::uint64_t non_finite_commands = 0;
  std::uint64_t rig_errors = 0;
  std::uint64_t commands_taken = 0;
  // The runout calibration.
  bool runout_calibrating = false;  ///< one is running (calibrate_runout accepted)
  bool runout_valid = false;        ///< the controller has a table (calibrated or loaded)
  std::uint64_t telemetry_dropped = 0;
  std::uint64_t events_dropped = 0;
  /// Events the supervisor could not put in its own per-period list (more than it holds).
  std::uint64_t supervisor_events_dropped = 0;
  /// Notices not queued: coalesced into a later one of their kind, or held back to keep room
  /// for transitions (event_queue.hpp).
  std::uint64_t notices_coalesced = 0;
  /// clock_nanosleep failures other than EINTR (each such period also counts as an overrun).
  std::uint64_t clock_errors = 0;
  /// The rig said it has shut itself off (RigStatus::kDeactivate); latched.
  bool rig_deactivated = false;
  /// Rig::why() when it did (a string with static storage, or one the rig keeps: "" if none).
  const char* rig_why = "";
  /// Reads that handed back the last sample, held (RigStatus::kNoNewSample).
  std::uint64_t held_samples = 0;
  /// The rig's amplifier faults in the last sample (bit a for axis a).
  std::uint32_t amp_fault_axes = 0;
  Pacing pacing = Pacing::kTimer;
  /// The rig's own counters (frame verdicts, heartbeat, emergencies: RigHealth).
  RigHealth rig{};
  // The live parameters (loop_params.hpp).
  std::uint64_t params_revision = 0;  ///< the set in effect
  /// CLOCK_MONOTONIC [s] when the loop took that set (0: the start's), for the hand-over's time.
  double params_taken_s = 0.0;
  /// The notch's phase this period while compensating (the schedule's, or an override's);
  /// theta_valid false otherwise.
  bool theta_valid = false;
  double theta_rad = 0.0;
  bool theta_override = false;  ///< an operator's theta holds against the schedule
  double theta_override_rad = 0.0;
  double theta_override_low_hz = 0.0;
  double theta_override_high_hz = 0.0;
};
using StatusBox = ParamMailbox<LoopStatus>;
/// A finished calibration's table, RT -> non-RT (announced by LoopEvent::kRunoutCalibrated),
/// for the per-rotor store (runout_store.hpp).
using RunoutBox = ParamMailbox<control::RunoutTable>;

struct LoopChannels {
  CommandQueue& commands;
  EventQueue& events;
  TelemetryRing& telemetry;
  StatusBox& status;
  RunoutBox* runout = nullptr;  ///< null: a finished table is not published
  /// Live parameter sets into the loop, taken at a period's start; null: none come.
  LoopParamsBox* params = nullptr;
  /// Excitation tests (excitation.hpp): plans in, their records out; null: none run.
  ExcitationPlanBox* excitation_plans = nullptr;
  ExcitationRing* excitation_records = nullptr;
};

class RtLoop {
 public:
  /// The loop borrows everything; all must outlive it. Throws std::invalid_argument on a
  /// config it cannot run (rate, limits) or axes that disagree.
  RtLoop(Rig& rig, control::Controller& controller, supervisor::Supervisor& supervisor,
         const LoopConfig& config, LoopChannels channels);

  /// Real-time safe: one period at loop clock now_s [s]. No allocation, no blocking, no
  /// exceptions; nothing non-finite reaches the rig.
  void period(double now_s) noexcept;

  /// The thread body: real-time set-up (reported in status and on stderr), then periods on
  /// absolute deadlines (clock_nanosleep, CLOCK_MONOTONIC, TIMER_ABSTIME) until stop is set;
  /// on the way out the coils are opened and a last status published.
  void run(const std::atomic<bool>& stop);

  /// How late this period's work ended past the next deadline [s] (<= 0: on time): counts
  /// the overrun and the streak the supervisor sees. run() calls it every period; a simulated
  /// clock (ambd simulate with loop faults) calls it in its place.
  void record_timing(double late_s, double now_s) noexcept;

  /// Builds and publishes the status snapshot now (RT thread, or before/after the thread).
  void publish_status() noexcept;

  [[nodiscard]] const supervisor::Decision& last_decision() const noexcept { return decision_; }
  [[nodiscard]] const RigCommand& last_command() const noexcept { return command_; }
  [[nodiscard]] const RigSample& last_sample() const noexcept { return sample_; }
  [[nodiscard]] double period_s() const noexcept { return period_s_; }
  /// Periods run so far, for any thread (the watchdog's liveness signal): one relaxed store
  /// per period.
  [[nodiscard]] const std::atomic<std::uint64_t>& heartbeat() const noexcept { return heartbeat_; }
  /// Any thread, any context (the terminate guard's handlers: one atomic store, so
  /// async-signal-safe): from its next period on, the loop commands coils off, zero current,
  /// and does nothing else until it stops.
  void request_coils_off() noexcept { coils_off_requested_.store(true, std::memory_order_release); }
  /// Periods that commanded coils off on that request (the guard waits for one).
  [[nodiscard]] const std::atomic<std::uint64_t>& coils_off_periods() const noexcept {
    return coils_off_periods_;
  }
  /// The wake-up latency's bins, for a reader off the RT thread (LatencyReader).
  [[nodiscard]] const LatencyHistogram& latency_histogram() const noexcept { return latency_; }
  /// The counters of status (overruns, bad samples, non-finite commands...) as of now.
  [[nodiscard]] const LoopStatus& counters() const noexcept { return status_; }

 private:
  /// Whether the whole sample is stale (flagged, repeated); the per-axis verdicts (out of
  /// range, non-finite, frozen) go to axis_bad_.
  bool sample_is_bad(const RigSample& sample) noexcept;
  void run_controller(const control::Measurement& m) noexcept;
  void limit(std::array<bool, control::kMaxAxes>& saturated) noexcept;
  void push_events(double now_s) noexcept;
  void notice(LoopNotice what, double now_s, double value) noexcept;
  void reply(const supervisor::OperatorCommand& command, supervisor::Reason why,
             double now_s) noexcept;  // why kNone: accepted
  /// A calibrate_runout command: started, or refused with the reason (its reply either way).
  void start_runout_calibration(const supervisor::OperatorCommand& command, double now_s) noexcept;
  /// Finishes a calibration whose time is up (before the period's command is taken).
  void finish_due_runout_calibration(double now_s) noexcept;
  /// Drops a calibration once the supervisor has left levitated (after its decision).
  void abort_runout_calibration_off_levitated(double now_s) noexcept;
  void push_runout_event(LoopEvent::Kind kind, double now_s, double value) noexcept;
  void open_coils() noexcept;
  /// A new live parameter set from the box, if one came: limiter, gains, theta override.
  void take_params() noexcept;
  /// Ends a theta override whose speed band the measured speed has left.
  void end_theta_override_off_band(double now_s) noexcept;

  Rig& rig_;
  control::Controller& controller_;
  control::CompensationControl* compensation_;  // null for a plain PID
  control::LiveTunable* tunable_;               // null: the controller takes no live gains
  supervisor::Supervisor& supervisor_;
  LoopConfig config_;
  LoopChannels channels_;
  double period_s_;
  std::size_t axes_;

  RigSample sample_{};
  std::uint64_t last_seq_ = 0;
  control::AxisArray last_displacement_m_{};
  std::array<std::uint32_t, control::kMaxAxes> repeats_{};
  std::array<bool, control::kMaxAxes> axis_bad_{};  // this sample's per-axis sanity verdict
  bool have_seq_ = false;
  supervisor::Decision decision_{};
  supervisor::ControllerMode previous_mode_ = supervisor::ControllerMode::kOff;
  control::AxisArray raw_ref_A_{};
  RigCommand command_{};
  std::array<bool, control::kMaxAxes> saturated_{};
  std::uint32_t overrun_streak_ = 0;
  bool rig_deactivated_ = false;  // latched: the rig said it will not come back
  std::uint32_t amp_fault_axes_ = 0;
  bool notch_theta_valid_ = false;  // the notch was given a theta this period
  double notch_theta_rad_ = 0.0;
  struct PendingNotice {
    double last_queued_s = -1e300;
    std::uint32_t periods = 0;  // since the last one queued
    double max_value = 0.0;
  };
  std::array<PendingNotice, kLoopNoticeKinds> notices_{};
  double runout_end_s_ = -1.0;  // a calibration's end on the loop clock; < 0: none running
  LoopParams params_{};         // the live set last taken (revision 0: the config's)
  ExcitationTest excitation_;   // a stepped-sine test, when one runs

  LatencyHistogram latency_{};
  LatencyHistogram compute_{};
  LoopStatus status_{};
  std::uint64_t periods_ = 0;
  std::atomic<std::uint64_t> heartbeat_{0};
  std::atomic<bool> coils_off_requested_{false};
  std::atomic<std::uint64_t> coils_off_periods_{0};
};

}  // namespace ambd::daemon
