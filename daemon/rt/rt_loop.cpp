#include "daemon/rt/rt_loop.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "daemon/rig/monotonic_clock.hpp"
#include "daemon/rt/period_lateness.hpp"
#include "daemon/rt/realtime_policy.hpp"

namespace ambd::daemon {
namespace {

using supervisor::ControllerMode;

constexpr long kNsPerS = 1'000'000'000L;
// The status snapshot is rebuilt every this many seconds of loop time.
constexpr double kStatusEvery_s = 0.01;
constexpr double kNoticeEvery_s = 1.0;  // per kind

void add_ns(timespec& t, long ns) noexcept {
  t.tv_nsec += ns;
  while (t.tv_nsec >= kNsPerS) {
    t.tv_nsec -= kNsPerS;
    ++t.tv_sec;
  }
}

bool finite_all(const control::AxisArray& v, std::size_t n) noexcept {
  for (std::size_t a = 0; a < n; ++a) {
    if (!std::isfinite(v[a])) return false;
  }
  return true;
}

}  // namespace

RtLoop::RtLoop(Rig& rig, control::Controller& controller, supervisor::Supervisor& supervisor,
               const LoopConfig& config, LoopChannels channels)
    : rig_(rig),
      controller_(controller),
      compensation_(dynamic_cast<control::CompensationControl*>(&controller)),
      tunable_(dynamic_cast<control::LiveTunable*>(&controller)),
      supervisor_(supervisor),
      config_(config),
      channels_(channels),
      period_s_(1.0 / config.rate_hz),
      axes_(rig.axes()),
      excitation_(period_s_, axes_, config.excitation) {
  if (!(config.rate_hz > 0.0) || !std::isfinite(config.rate_hz)) {
    throw std::invalid_argument("rt loop: rate_hz must be positive");
  }
  if (!(config.limiter.current_limit_A > 0.0) || !(config.limiter.slew_A_per_s > 0.0)) {
    throw std::invalid_argument("rt loop: the current and slew limits must be positive");
  }
  if (controller.axes() != axes_ || supervisor.config().axes != axes_ ||
      axes_ > control::kMaxAxes) {
    throw std::invalid_argument("rt loop: the rig, controller and supervisor axes disagree");
  }
  // A modal notch's conical phase must follow the speed as its translational one does.
  const supervisor::ThetaSchedule& schedule = supervisor.schedule();
  const bool modal = compensation_ != nullptr && compensation_->has_conical_notch();
  if (schedule.has_conical() && !modal) {
    throw std::invalid_argument(
        "rt loop: the theta schedule has conical phases but the controller has no modal notch");
  }
  if (modal && !schedule.empty() && !schedule.has_conical()) {
    throw std::invalid_argument(
        "rt loop: the controller's modal notch needs a theta schedule with conical phases "
        "(conical_theta_deg)");
  }
  params_.limiter = config.limiter;
  if (tunable_ != nullptr) params_.gains = tunable_->live_gains();
}

bool RtLoop::sample_is_bad(const RigSample& s) noexcept {
  // Each axis on its own: one frozen or failed probe among live ones is the usual failure,
  // and the supervisor can still land on the others.
  axis_bad_ = {};
  for (std::size_t a = 0; a < axes_; ++a) {
    const double x = s.measurement.displacement_m[a];
    const bool same = have_seq_ && x == last_displacement_m_[a];
    // Saturating: a wrapped count would call a frozen probe live again after 2^32 periods.
    repeats_[a] = same ? std::max(repeats_[a], repeats_[a] + 1) : 0;
    const bool stuck =
        config_.sanity.stuck_samples > 0 && repeats_[a] >= config_.sanity.stuck_samples;
    axis_bad_[a] =
        stuck || !std::isfinite(x) || std::abs(x) > config_.sanity.max_displacement_m ||
        (controller_.needs_measured_current() && !std::isfinite(s.measurement.current_A[a]));
  }
  last_displacement_m_ = s.measurement.displacement_m;
  if (s.flagged_stale) return true;
  return have_seq_ && s.seq == last_seq_;  // repeated: the rig did not refresh
}

void RtLoop::run_controller(const control::Measurement& m) noexcept {
  const supervisor::Decision& d = decision_;
  if (d.reset_controller) controller_.reset();
  if (compensation_ != nullptr) {
    // The supervisor owns the mode; the compound controller follows it.
    if (d.restart_compensation) (void)compensation_->enable_compensation();
    if (d.mode != ControllerMode::kCompensating &&
        previous_mode_ == ControllerMode::kCompensating) {
      compensation_->disable_compensation();
    }
    // An operator's theta holds against the schedule while it lasts (end_theta_override_...).
    notch_theta_valid_ = false;
    if (d.mode == ControllerMode::kCompensating && params_.theta_override.active) {
      notch_theta_valid_ = compensation_->set_notch_theta(params_.theta_override.theta_rad);
      notch_theta_rad_ = params_.theta_override.theta_rad;
    } else if (d.mode == ControllerMode::kCompensating && d.theta_scheduled) {
      notch_theta_valid_ = compensation_->set_notch_theta(d.theta_rad);
      notch_theta_rad_ = d.theta_rad;
    }
    if (d.mode == ControllerMode::kCompensating && d.conical_theta_scheduled) {
      (void)compensation_->set_conical_notch_theta(d.conical_theta_rad);
    }
    // The harmonic output fades out beside the PID after compensation ends.
    if (d.mode == ControllerMode::kPid) compensation_->fade_compensation(d.compensation_weight);
  }
  previous_mode_ = d.mode;
  switch (d.mode) {
    case ControllerMode::kOff:
      raw_ref_A_ = {};
      return;
    case ControllerMode::kPid:
    case ControllerMode::kCompensating:
      controller_.step(m, d.position_ref_m, raw_ref_A_);
      return;
  }
}

void RtLoop::limit(std::array<bool, control::kMaxAxes>& saturated) noexcept {
  const double limit_A = config_.limiter.current_limit_A;
  const double step_A = config_.limiter.slew_A_per_s * period_s_;
  control::AxisArray out{};
  saturated = {};
  if (decision_.coils_on) {
    for (std::size_t a = 0; a < axes_; ++a) {
      double i = raw_ref_A_[a];
      if (!std::isfinite(i)) i = 0.0;  // counted by the caller
      if (i > limit_A || i < -limit_A) {
        saturated[a] = true;
        i = std::clamp(i, -limit_A, limit_A);
      }
      const double previous =
          command_.coils_on && command_.axis_coils_on[a] ? command_.current_ref_A[a] : 0.0;
      out[a] = std::clamp(i, previous - step_A, previous + step_A);
    }
  }
  for (std::size_t a = 0; a < control::kMaxAxes; ++a) {
    command_.axis_coils_on[a] = !decision_.failed_axes[a];
    if (decision_.failed_axes[a]) out[a] = 0.0;  // no slew: the amplifier is disabled
  }
  command_.current_ref_A = out;
  command_.coils_on = decision_.coils_on;
  command_.speed_setpoint_hz =
      std::isfinite(decision_.speed_setpoint_hz) ? decision_.speed_setpoint_hz : 0.0;
}

void RtLoop::notice(LoopNotice what, double now_s, double value) noexcept {
  PendingNotice& n = notices_[static_cast<std::size_t>(what) % notices_.size()];
  if (n.periods < UINT32_MAX) ++n.periods;
  n.max_value = n.periods == 1 ? value : std::max(n.max_value, value);
  const bool room =
      channels_.events.size() + kEventSlotsKeptFromNotices < channels_.events.capacity();
  // The per-period kinds are coalesced; the one-off ones (an override's end, a refused set)
  // are events the main thread acts on, each queued (or dropped and counted) on its own.
  const bool per_period =
      what != LoopNotice::kThetaOverrideEnded && what != LoopNotice::kParamsRefused;
  if ((per_period && now_s - n.last_queued_s < kNoticeEvery_s) || !room) {
    ++status_.notices_coalesced;
    return;
  }
  LoopEvent e;
  e.kind = LoopEvent::Kind::kNotice;
  e.notice = what;
  e.t_s = now_s;
  e.value = n.max_value;
  e.count = n.periods;
  if (!channels_.events.try_push(e)) return;
  n = {.last_queued_s = now_s, .periods = 0, .max_value = 0.0};
}

void RtLoop::reply(const supervisor::OperatorCommand& command, supervisor::Reason why,
                   double now_s) noexcept {
  LoopEvent e;
  e.kind = LoopEvent::Kind::kReply;
  e.reply = {.id = command.id,
             .type = command.type,
             .accepted = why == supervisor::Reason::kNone,
             .reason = why};
  e.t_s = now_s;
  (void)channels_.events.try_push(e);
}

void RtLoop::push_runout_event(LoopEvent::Kind kind, double now_s, double value) noexcept {
  LoopEvent e;
  e.kind = kind;
  e.t_s = now_s;
  e.value = value;
  e.speed_hz = sample_.measurement.speed_hz;
  (void)channels_.events.try_push(e);
}

void RtLoop::start_runout_calibration(const supervisor::OperatorCommand& command,
                                      double now_s) noexcept {
  using supervisor::Reason;
  const double speed_hz = sample_.measurement.speed_hz;
  Reason why = Reason::kNone;
  if (compensation_ == nullptr || compensation_->runout_table().order_count() == 0) {
    why = Reason::kNoRunoutCalibration;
  } else if (runout_end_s_ >= 0.0) {
    why = Reason::kCalibrating;
  } else if (decision_.state != supervisor::State::kLevitated) {
    why = Reason::kWrongState;
  } else if (!std::isfinite(speed_hz) || speed_hz < 0.0) {
    why = Reason::kSpeedInvalid;
  } else if (speed_hz <= 0.0 || speed_hz > config_.runout.max_speed_hz) {
    why = Reason::kSpeedOutOfRange;
  } else if (!std::isfinite(command.duration_s) || command.duration_s * speed_hz < 3.0) {
    // The table is the last revolution's average, taken once it differs little from the one
    // before: that needs two whole revolutions after the first.
    why = Reason::kInvalidDuration;
  } else if (!compensation_->start_runout_calibration()) {
    why = Reason::kNoRunoutCalibration;  // e.g. a stiffness identification is running
  }
  if (why == Reason::kNone) runout_end_s_ = now_s + command.duration_s;
  reply(command, why, now_s);
}

void RtLoop::finish_due_runout_calibration(double now_s) noexcept {
  if (runout_end_s_ < 0.0 || now_s + 0.5 * period_s_ < runout_end_s_) return;
  runout_end_s_ = -1.0;
  const bool settled = compensation_->finish_runout_calibration();
  if (settled && channels_.runout != nullptr) {
    channels_.runout->write(compensation_->runout_table());
  }
  push_runout_event(
      settled ? LoopEvent::Kind::kRunoutCalibrated : LoopEvent::Kind::kRunoutCalibrationUnsettled,
      now_s, compensation_->runout_calibration_change());
}

void RtLoop::abort_runout_calibration_off_levitated(double now_s) noexcept {
  if (runout_end_s_ < 0.0 || decision_.state == supervisor::State::kLevitated) return;
  runout_end_s_ = -1.0;
  compensation_->abort_runout_calibration();
  push_runout_event(LoopEvent::Kind::kRunoutCalibrationAborted, now_s,
                    static_cast<double>(decision_.state));
}

void RtLoop::push_events(double now_s) noexcept {
  status_.supervisor_events_dropped += decision_.events.dropped();
  for (const supervisor::Event& ev : decision_.events) {
    LoopEvent e;
    e.kind = LoopEvent::Kind::kSupervisor;
    e.event = ev;
    e.t_s = now_s;
    (void)channels_.events.try_push(e);
  }
  if (decision_.reply) {
    LoopEvent e;
    e.kind = LoopEvent::Kind::kReply;
    e.reply = *decision_.reply;
    e.t_s = now_s;
    (void)channels_.events.try_push(e);
  }
}

void RtLoop::take_params() noexcept {
  if (channels_.params == nullptr) return;
  LoopParams next;
  if (!channels_.params->try_read(next)) return;
  // The gains first: a set the controller refuses is not taken at all (its limiter included).
  // Unchanged gains are not set again (set_live_gains re-bases the PID).
  if (next.has_gains && tunable_ != nullptr && !(next.gains == params_.gains) &&
      !tunable_->set_live_gains(next.gains)) {
    notice(LoopNotice::kParamsRefused, status_.t_s, static_cast<double>(next.revision));
    return;
  }
  if (next.limiter.current_limit_A > 0.0 && next.limiter.slew_A_per_s > 0.0) {
    config_.limiter = next.limiter;
  }
  // The zone thresholds were checked as the supervisor checks them (live_params.cpp): a
  // refusal here is a set built past that check, noticed, the supervisor's kept.
  if (next.has_zones && !supervisor_.set_zone_limits(next.zones)) {
    notice(LoopNotice::kParamsRefused, status_.t_s, static_cast<double>(next.revision));
  }
  params_ = next;
  status_.params_revision = next.revision;
  status_.params_taken_s = monotonic_s();
}

void RtLoop::end_theta_override_off_band(double now_s) noexcept {
  ThetaOverride& o = params_.theta_override;
  if (!o.active) return;
  const double speed_hz = sample_.measurement.speed_hz;
  if (std::isfinite(speed_hz) && speed_hz >= o.low_hz && speed_hz <= o.high_hz) return;
  o.active = false;
  notice(LoopNotice::kThetaOverrideEnded, now_s, speed_hz);
}

void RtLoop::period(double now_s) noexcept {
  // The process is going down (terminate_guard.hpp): coils off, and nothing else.
  if (coils_off_requested_.load(std::memory_order_acquire)) {
    open_coils();
    coils_off_periods_.fetch_add(1, std::memory_order_release);
    return;
  }
  // 0. A new live parameter set is taken whole, before anything of this period runs.
  take_params();
  // 1. The rig's sample, and whether it can be trusted.
  // A held sample (no new one yet, within the rig's hold) is not a bad one: the supervisor
  // judges it as it stands, and the controller is not stepped on it (its command holds).
  const RigStatus read_status = rig_.read(sample_);
  const bool held = read_status == RigStatus::kNoNewSample && !sample_.flagged_stale;
  const bool stale = (sample_is_bad(sample_) && !held) ||
                     (read_status != RigStatus::kOk && read_status != RigStatus::kNoNewSample);
  bool bad = stale;
  for (std::size_t a = 0; a < axes_; ++a) bad = bad || axis_bad_[a];
  if (read_status == RigStatus::kDeactivate && !rig_deactivated_) {
    notice(LoopNotice::kRigEmergency, now_s, static_cast<double>(rig_.health().emergency_reason));
    status_.rig_why = rig_.why();
  }
  rig_deactivated_ = rig_deactivated_ || read_status == RigStatus::kDeactivate;
  if (read_status == RigStatus::kError || read_status == RigStatus::kDeactivate) {
    ++status_.rig_errors;
    notice(LoopNotice::kRigReadFailed, now_s, static_cast<double>(read_status));
  }
  if (held) ++status_.held_samples;
  if (bad) ++status_.bad_samples;
  std::uint32_t amp_faults = 0;
  for (std::size_t a = 0; a < axes_; ++a) {
    if (sample_.amp_fault[a]) amp_faults |= 1U << a;
  }
  if (amp_faults != 0 && amp_faults != amp_fault_axes_) {
    notice(LoopNotice::kRigAmpFault, now_s, static_cast<double>(amp_faults));
  }
  amp_fault_axes_ = amp_faults;
  have_seq_ = true;
  last_seq_ = sample_.seq;

  // 2. The supervisor, with at most one operator command.
  supervisor::SupervisorInputs in;
  in.measurement = sample_.measurement;
  in.speed_valid =
      std::isfinite(sample_.measurement.speed_hz) && sample_.measurement.speed_hz >= 0.0;
  in.sample_stale = stale;
  in.displacement_bad = axis_bad_;
  in.harmonic_diverged = compensation_ != nullptr && compensation_->compensation_status().diverged;
  in.current_saturated = saturated_;
  in.overrun_streak = overrun_streak_;
  in.rig_deactivated = rig_deactivated_;
  finish_due_runout_calibration(now_s);
  supervisor::OperatorCommand command;
  if (channels_.commands.try_pop(command)) {
    using supervisor::CommandType;
    ++status_.commands_taken;
    const bool calibrating = runout_end_s_ >= 0.0;
    if (command.type == CommandType::kLevitate &&
        !levitation_permitted(rig_.requires_realtime(), status_.realtime,
                              config_.allow_non_realtime)) {
      reply(command, supervisor::Reason::kNotRealtime, now_s);
    } else if (command.type == CommandType::kCalibrateRunout) {
      start_runout_calibration(command, now_s);
    } else if (calibrating && (command.type == CommandType::kSetSpeed ||
                               command.type == CommandType::kEnableCompensation)) {
      reply(command, supervisor::Reason::kCalibrating, now_s);  // it needs a steady slow roll
    } else {
      in.command = command;
    }
  }
  decision_ = supervisor_.update(now_s, in);
  abort_runout_calibration_off_levitated(now_s);
  end_theta_override_off_band(now_s);
  // An excitation test starts, or stops, on this decision: before its signal is added.
  excitation_.update(channels_.excitation_plans, decision_, now_s, channels_.excitation_records);

  // 3. The controller as the decision says, then the limiter. A bad sample is not fed to the
  // controller: the previous command is held (slew-limited) until the supervisor decides. A
  // reading the supervisor found implausible (in range, but one the rotor cannot have reached)
  // is as bad as one the sanity check refused.
  // The axes the supervisor has given up (their coils off) do not count: the controller sees
  // them at their reference, so a coupled controller's other outputs stay finite.
  bool usable = !stale && !held;
  control::Measurement fed = sample_.measurement;
  for (std::size_t a = 0; a < axes_; ++a) {
    if (decision_.failed_axes[a]) {
      fed.displacement_m[a] = decision_.position_ref_m[a];
      fed.current_A[a] = 0.0;
    } else {
      // A controller that flies on without the current (the supervisor has ended its
      // compensation) gets a finite one: its fading harmonic parts still read it.
      if (!std::isfinite(fed.current_A[a])) fed.current_A[a] = 0.0;
      usable = usable && !axis_bad_[a] && !decision_.implausible_axes[a];
    }
  }
  excitation_.add_to_controller_input(fed);
  if (usable || decision_.mode == ControllerMode::kOff) run_controller(fed);
  for (std::size_t a = 0; a < axes_; ++a) {
    if (decision_.failed_axes[a]) raw_ref_A_[a] = 0.0;
  }
  excitation_.add_to_current(raw_ref_A_);
  if (!finite_all(raw_ref_A_, axes_)) {
    ++status_.non_finite_commands;
    notice(LoopNotice::kNonFiniteCommand, now_s, 0.0);
  }
  limit(saturated_);
  excitation_.record(sample_.measurement.displacement_m, command_.current_ref_A, now_s,
                     channels_.excitation_records);

  // 4. Out to the rig, then to the observers.
  const RigStatus write_status = rig_.write(command_);
  if (write_status == RigStatus::kDeactivate && !rig_deactivated_) {
    notice(LoopNotice::kRigEmergency, now_s, static_cast<double>(rig_.health().emergency_reason));
    status_.rig_why = rig_.why();
  }
  rig_deactivated_ = rig_deactivated_ || write_status == RigStatus::kDeactivate;
  if (write_status != RigStatus::kOk) {
    ++status_.rig_errors;
    notice(LoopNotice::kRigWriteFailed, now_s, static_cast<double>(write_status));
  }
  push_events(now_s);
  TelemetryRecord rec;
  rec.t_s = now_s;
  rec.seq = sample_.seq;
  rec.measurement = sample_.measurement;
  rec.current_ref_A = command_.current_ref_A;
  rec.plant_force_N = sample_.plant_force_N;
  rec.has_plant_force = sample_.has_plant_force;
  rec.state = decision_.state;
  rec.mode = decision_.mode;
  (void)channels_.telemetry.try_push(rec);

  ++periods_;
  heartbeat_.store(periods_, std::memory_order_relaxed);
  status_.t_s = now_s;
  const auto every =
      static_cast<std::uint64_t>(std::max(1.0, std::round(kStatusEvery_s / period_s_)));
  if (periods_ % every == 0) publish_status();
}

void RtLoop::publish_status() noexcept {
  LoopStatus& s = status_;
  s.periods = periods_;
  s.state = decision_.state;
  s.mode = decision_.mode;
  s.coils_on = command_.coils_on;
  s.zone = decision_.zone;
  s.displacement_fraction = decision_.displacement_fraction;
  s.plane_zone = decision_.plane_zone;
  s.plane_fraction = decision_.plane_fraction;
  s.alarms = decision_.alarms;
  s.latched_trip = decision_.latched_trip;
  s.displacement_m = sample_.measurement.displacement_m;
  s.current_ref_A = command_.current_ref_A;
  s.speed_hz = sample_.measurement.speed_hz;
  // O(1) only: the percentiles and buckets are computed by the reader (LatencyReader).
  s.latency_max_s = latency_.max_s();
  s.latency_count = latency_.count();
  s.latency_sum_s = latency_.sum_s();
  s.compute_mean_s = compute_.mean_s();
  s.compute_max_s = compute_.max_s();
  s.runout_calibrating = runout_end_s_ >= 0.0;
  s.runout_valid = compensation_ != nullptr && compensation_->runout_table().valid();
  s.telemetry_dropped = channels_.telemetry.dropped();
  s.events_dropped = channels_.events.dropped();
  s.rig_deactivated = rig_deactivated_;
  if (rig_deactivated_) s.rig_why = rig_.why();  // a rig may learn its reason a frame later
  s.amp_fault_axes = amp_fault_axes_;
  s.pacing = config_.pacing;
  s.rig = rig_.health();
  s.theta_valid = notch_theta_valid_;
  s.theta_rad = notch_theta_rad_;
  s.theta_override = params_.theta_override.active;
  s.theta_override_rad = params_.theta_override.theta_rad;
  s.theta_override_low_hz = params_.theta_override.low_hz;
  s.theta_override_high_hz = params_.theta_override.high_hz;
  channels_.status.write(s);
}

void RtLoop::record_timing(double late_s, double now_s) noexcept {
  if (late_s > 0.0) {
    ++status_.overruns;
    ++overrun_streak_;
    notice(LoopNotice::kOverrun, now_s, late_s);
  } else {
    overrun_streak_ = 0;
  }
}

void RtLoop::open_coils() noexcept {
  command_ = RigCommand{};
  (void)rig_.write(command_);
}

void RtLoop::run(const std::atomic<bool>& stop) {
  const RtSetupResult rt = setup_realtime_thread(config_.rt);
  status_.realtime = rt.realtime();
  status_.priority = rt.priority;
  if (rt.realtime()) {
    std::fprintf(stderr, "<6>ambd: rt thread: SCHED_FIFO priority %d, memory locked%s\n",
                 rt.priority, config_.rt.cpu >= 0 ? ", pinned" : "");
  } else {
    for (const std::string& p : rt.problems) {
      std::fprintf(stderr, "<4>ambd: rt set-up refused: %s\n", p.c_str());
    }
    std::fprintf(stderr,
                 "<4>ambd: running WITHOUT real-time guarantees (SCHED_OTHER%s); fine for the "
                 "sim rig, not for a real one\n",
                 rt.memory_locked ? ", memory locked" : ", memory not locked");
    if (!levitation_permitted(rig_.requires_realtime(), false, config_.allow_non_realtime)) {
      std::fprintf(stderr,
                   "<3>ambd: %s rig without real time: levitate will be refused "
                   "(rt.allow_non_realtime is false)\n",
                   rig_.backend());
    }
  }
  // The rig's lifecycle: active from here to the end of run(). A rig that cannot be
  // activated is as one that shut itself off: the supervisor faults at once.
  if (rig_.activate() != RigStatus::kOk) {
    std::fprintf(stderr, "<3>ambd: the %s rig could not be activated: %s\n", rig_.backend(),
                 rig_.why());
    rig_deactivated_ = true;
    status_.rig_why = rig_.why();
  }
  const bool rig_paced = config_.pacing == Pacing::kRig && rig_.can_pace();
  status_.running = true;
  publish_status();

  const long period_ns = std::lround(period_s_ * 1e9);
  const timespec start = monotonic_now();
  status_.clock_origin_s = seconds_of(start);
  publish_status();
  timespec deadline = start;
  while (!stop.load(std::memory_order_acquire)) {
    add_ns(deadline, period_ns);
    int err = 0;
    if (rig_paced) {
      // Clocked by the rig's sensor frame: the period starts when it has come, or half a
      // period past its due time (a lost frame: the rig holds its last sample). The deadline
      // then moves to the frame, so the rig's clock sets the rate and the two cannot beat.
      const std::int64_t due_ns =
          static_cast<std::int64_t>(deadline.tv_sec) * kNsPerS + deadline.tv_nsec;
      if (rig_.wait_for_sample(due_ns + period_ns / 2)) deadline = monotonic_now();
    } else {
      do {
        err = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr);
      } while (err == EINTR);
    }
    const timespec woke = monotonic_now();
    // The wait failed (EINVAL, EFAULT: nothing a running loop recovers from by itself): the
    // period runs unpaced, so it counts as an overrun, and a run of them is the supervisor's
    // overrun streak, a landing.
    const bool clock_failed = err != 0;
    const double latency_s = seconds_of(woke) - seconds_of(deadline);
    latency_.add(latency_s);

    period(seconds_of(deadline) - seconds_of(start));

    const timespec done = monotonic_now();
    compute_.add(seconds_of(done) - seconds_of(woke));
    const PeriodLateness lateness = lateness_of(seconds_of(done) - seconds_of(deadline), period_s_);
    const double now_s = seconds_of(done) - seconds_of(start);
    if (clock_failed) {
      ++status_.clock_errors;
      notice(LoopNotice::kClockFailed, now_s, static_cast<double>(err));
    }
    record_timing(clock_failed ? std::max(lateness.late_s, period_s_) : lateness.late_s, now_s);
    for (long m = 0; m < lateness.skipped; ++m) add_ns(deadline, period_ns);
  }
  open_coils();
  (void)rig_.deactivate();
  status_.running = false;
  publish_status();
}

}  // namespace ambd::daemon
