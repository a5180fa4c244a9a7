#include "daemon/rig/can_rig.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "daemon/rig/can_fields.hpp"
#include "daemon/rig/monotonic_clock.hpp"

namespace ambd::daemon {
namespace {

using can::Field;
using can::index;

std::int64_t ns_of(double seconds) noexcept {
  return static_cast<std::int64_t>(std::llround(seconds * 1e9));
}

// The DBC's Reason value table (config/rig.dbc, VAL_ 128 Reason), as why() says it.
const char* emergency_text(std::uint8_t reason) noexcept {
  switch (reason) {
    case 1:
      return "the rig went safe: dead_man (no valid command within its dead-man time)";
    case 2:
      return "the rig went safe: amplifier_fault";
    case 3:
      return "the rig went safe: over_current";
    case 4:
      return "the rig went safe: over_temperature";
    case 5:
      return "the rig went safe: bus_under_voltage";
    case 6:
      return "the rig went safe: emergency_stop";
    case 7:
      return "the rig went safe: sensor_fault";
    default:
      return "the rig went safe (its status says Safe; no emergency reason received)";
  }
}

bool carries(const can::FrameLayout& layout, Field first, Field last) noexcept {
  for (std::size_t s = 0; s < layout.slot_count; ++s) {
    if (layout.slots[s].field >= first && layout.slots[s].field <= last) return true;
  }
  return false;
}

}  // namespace

CanRig::CanRig(std::unique_ptr<can::CanLink> link, const CanRigConfig& config)
    : link_(std::move(link)),
      config_(config),
      receiver_(
          can::ReceiverConfig{.variant = config.variant,
                              .from = can::Node::kRig,
                              .axes = config.axes,
                              .control_period_s = config.period_s,
                              .max_lost_frames = config.max_lost_frames,
                              .max_displacement_rate_m_per_s = config.max_displacement_rate_m_per_s,
                              .max_speed_rate_hz_per_s = config.max_speed_rate_hz_per_s}),
      transmitter_(config.variant, can::Node::kAmbd, config.axes),
      origin_ns_(monotonic_ns()) {
  if (!link_) throw std::invalid_argument("can rig: no link");
  if (config.hold_periods > 1000) throw std::invalid_argument("can rig: hold_periods > 1000");
  if (!(config.heartbeat_timeout_s > 0.0) || !(config.configure_timeout_s > 0.0)) {
    throw std::invalid_argument("can rig: the heartbeat and configure timeouts must be > 0");
  }
  for (const can::FrameLayout& layout : can::all_layouts()) {
    const can::FrameSpec& f = layout.frame;
    if (f.variant != config.variant || f.sender != can::Node::kRig || f.min_axes > config.axes) {
      continue;
    }
    if (carries(layout, Field::kState, Field::kState)) status_id_ = f.id;
    if (carries(layout, Field::kReason, Field::kReason)) emergency_id_ = f.id;
    if (f.schedule != can::Schedule::kControlPeriod) continue;
    if (period_frame_count_ == kMaxPeriodFrames) throw std::logic_error("can rig: frames");
    period_frames_[period_frame_count_++] =
        PeriodFrame{.id = f.id,
                    .displacement = carries(layout, Field::kDisplacement1, Field::kDisplacement4),
                    .accepted_at_read = 0};
  }
  if (status_id_ == 0 || emergency_id_ == 0 || period_frame_count_ == 0) {
    throw std::logic_error("can rig: the protocol has no status, emergency or sample frame");
  }
}

double CanRig::time_s() const noexcept {
  return static_cast<double>(monotonic_ns() - origin_ns_) * 1e-9;
}

void CanRig::set_why(const char* text) noexcept {
  std::snprintf(why_buffer_.data(), why_buffer_.size(), "%s", text);
  why_ = why_buffer_.data();
}

void CanRig::take(const can::ReceivedFrame& received) noexcept {
  const can::Verdict verdict = receiver_.receive(received.frame);
  if (!can::accepted(verdict)) return;
  const can::FieldValues& v = receiver_.values();
  const std::uint32_t id = received.frame.id;
  for (std::size_t p = 0; p < period_frame_count_; ++p) {
    if (period_frames_[p].id == id && period_frames_[p].displacement) {
      newest_sample_ns_ = received.rx_time_ns;
    }
  }
  if (id == status_id_) {
    ++status_frames_;
    last_status_ns_ = received.rx_time_ns;
    heartbeat_lost_ = false;
    rig_state_ = static_cast<RigState>(std::lround(v[index(Field::kState)]));
    dead_man_s_ = v[index(Field::kDeadManTimeout)];
    if (!active_) return;
    if (rig_state_ == RigState::kReady || rig_state_ == RigState::kActive) rig_was_up_ = true;
    // The emergency frame may have been lost: a status of Safe after the rig was up says it.
    if (rig_state_ == RigState::kSafe && rig_was_up_ && !deactivated_) {
      deactivated_ = true;
      why_ = emergency_text(health_.emergency_reason);
    }
  } else if (id == emergency_id_) {
    ++health_.emergencies;
    // A rig still safe from before ambd started repeats its emergency frame until it is
    // re-activated (docs/rig-protocol.md, "Re-activation"): not a new shut-down.
    if (!active_ || !rig_was_up_) return;
    deactivated_ = true;
    if (health_.emergency_reason != 0) return;  // the first reason stands
    health_.emergency_reason = static_cast<std::uint8_t>(std::lround(v[index(Field::kReason)]));
    why_ = emergency_text(health_.emergency_reason);
  }
}

void CanRig::drain() noexcept {
  can::ReceivedFrame received;
  while (link_->receive(received) == can::LinkStatus::kOk) take(received);
}

bool CanRig::fresh(bool displacement_only) const noexcept {
  for (std::size_t p = 0; p < period_frame_count_; ++p) {
    const PeriodFrame& f = period_frames_[p];
    if (displacement_only && !f.displacement) continue;
    if (receiver_.accepted_frames(f.id) == f.accepted_at_read) return false;
  }
  return true;
}

RigStatus CanRig::configure() noexcept {
  const std::int64_t deadline_ns = monotonic_ns() + ns_of(config_.configure_timeout_s);
  const std::uint64_t before = status_frames_;
  while (status_frames_ == before) {
    drain();
    if (status_frames_ != before) break;
    if (!link_->wait_for_frame(deadline_ns) && monotonic_ns() >= deadline_ns) {
      drain();
      if (status_frames_ != before) break;
      char text[160];
      std::snprintf(text, sizeof text, "no valid status frame from the rig on %s within %g s",
                    link_->name(), config_.configure_timeout_s);
      set_why(text);
      return RigStatus::kError;
    }
  }
  return RigStatus::kOk;
}

RigStatus CanRig::activate() noexcept {
  drain();
  for (std::size_t p = 0; p < period_frame_count_; ++p) {
    period_frames_[p].accepted_at_read = receiver_.accepted_frames(period_frames_[p].id);
  }
  active_ = true;
  rig_was_up_ = false;
  age_ = 0;
  have_sample_ = false;
  // The heartbeat is judged from now: a status frame before activation counts as one.
  if (last_status_ns_ == 0) last_status_ns_ = monotonic_ns();
  return RigStatus::kOk;
}

RigStatus CanRig::deactivate() noexcept {
  active_ = false;
  return RigStatus::kOk;
}

void CanRig::fill_sample(RigSample& sample) noexcept {
  held_.measurement = can::measurement_from(receiver_.values());
  held_.seq = ++seq_;
  held_.time_s = static_cast<double>(newest_sample_ns_ - origin_ns_) * 1e-9;
  held_.has_plant_force = false;
  held_.plant_force_N = {};
  for (std::size_t a = 0; a < control::kMaxAxes; ++a) {
    // The rig's own sensor diagnosis makes the reading one the loop does not trust.
    if (a < config_.axes &&
        receiver_.values()[index(can::axis_field(Field::kSensorFault1, a))] >= 0.5) {
      held_.measurement.displacement_m[a] = std::nan("");
    }
  }
  for (std::size_t p = 0; p < period_frame_count_; ++p) {
    period_frames_[p].accepted_at_read = receiver_.accepted_frames(period_frames_[p].id);
  }
  have_sample_ = true;
  age_ = 0;
  sample = held_;
}

RigStatus CanRig::read(RigSample& sample) noexcept {
  ++health_.reads;
  drain();
  const can::FieldValues& v = receiver_.values();
  for (std::size_t a = 0; a < control::kMaxAxes; ++a) {
    held_.amp_fault[a] = a < config_.axes && v[index(can::axis_field(Field::kAmpFault1, a))] >= 0.5;
  }
  RigStatus status = RigStatus::kOk;
  if (have_sample_ || fresh(true)) {
    if (fresh(true)) {
      fill_sample(sample);
    } else {
      ++age_;
      held_.age_periods = age_;
      held_.flagged_stale = age_ > config_.hold_periods;
      sample = held_;
      status = RigStatus::kNoNewSample;
      ++(held_.flagged_stale ? health_.stale_reads : health_.held_reads);
    }
  } else {
    // Nothing to hold yet: the sample is stale until the rig's first sensor frames.
    held_.flagged_stale = true;
    sample = held_;
    ++health_.stale_reads;
    status = RigStatus::kNoNewSample;
  }
  sample.amp_fault = held_.amp_fault;
  const bool late_heartbeat =
      active_ && monotonic_ns() - last_status_ns_ > ns_of(config_.heartbeat_timeout_s);
  if (late_heartbeat && !heartbeat_lost_) {
    heartbeat_lost_ = true;
    ++health_.heartbeat_timeouts;
  }
  if (deactivated_) {
    sample.flagged_stale = true;
    health_.ok = false;
    return RigStatus::kDeactivate;
  }
  if (heartbeat_lost_) {
    ++health_.errors;
    health_.ok = false;
    set_why("the rig's status frame (its heartbeat) stopped");
    return RigStatus::kError;
  }
  health_.ok = true;
  return status;
}

RigStatus CanRig::write(const RigCommand& command) noexcept {
  ++health_.writes;
  if (!active_) return RigStatus::kOk;
  can::put_command(command, config_.axes, command_fields_);
  const std::size_t n = transmitter_.encode_period(command_fields_, out_);
  RigStatus status = RigStatus::kOk;
  if (n == 0) {
    ++health_.unencodable_commands;
    ++health_.errors;
    status = RigStatus::kError;
  }
  for (std::size_t f = 0; f < n; ++f) {
    if (link_->send(out_[f]) != can::LinkStatus::kOk) {
      ++health_.send_failures;
      ++health_.errors;
      status = RigStatus::kError;
    }
  }
  return deactivated_ ? RigStatus::kDeactivate : status;
}

RigHealth CanRig::health() const noexcept {
  RigHealth h = health_;
  for (std::size_t v = 0; v < kRigFrameVerdicts; ++v) {
    h.frame_verdicts[v] = receiver_.count(static_cast<can::Verdict>(v));
  }
  h.frames_lost = receiver_.lost_frames();
  h.rig_state = static_cast<std::uint8_t>(rig_state_);
  return h;
}

bool CanRig::wait_for_sample(std::int64_t deadline_ns) noexcept {
  for (;;) {
    drain();
    if (fresh(false)) return true;
    // By the deadline whatever comes: a flood of other frames must not hold the period.
    if (!link_->wait_for_frame(deadline_ns) || monotonic_ns() >= deadline_ns) {
      drain();
      return fresh(true);
    }
  }
}

}  // namespace ambd::daemon
