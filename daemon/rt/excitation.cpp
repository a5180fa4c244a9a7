#include "daemon/rt/excitation.hpp"

#include <cmath>

namespace ambd::daemon {

const char* to_string(ExcitationRecord::Why why) noexcept {
  using W = ExcitationRecord::Why;
  switch (why) {
    case W::kNone:
      return "none";
    case W::kNotLevitated:
      return "not_levitated";
    case W::kBusy:
      return "busy";
    case W::kBadPlan:
      return "bad_plan";
    case W::kAmplitudeLimit:
      return "amplitude_limit";
    case W::kLeftLevitated:
      return "left_levitated";
    case W::kZoneC:
      return "zone_c";
  }
  return "unknown";
}

ExcitationRecord::Why ExcitationTest::check(const ExcitationPlan& p,
                                            const supervisor::Decision& d) const noexcept {
  using W = ExcitationRecord::Why;
  if (running_) return W::kBusy;
  if (d.state != supervisor::State::kLevitated) return W::kNotLevitated;
  const std::uint32_t all = axes_ >= 32 ? ~0U : (1U << axes_) - 1U;
  if (p.axis_mask == 0 || (p.axis_mask & ~all) != 0 || p.frequency_count == 0 ||
      p.frequency_count > kMaxExcitationFrequencies) {
    return W::kBadPlan;
  }
  control::SteppedSine probe;
  for (std::uint32_t i = 0; i < p.frequency_count; ++i) {
    if (!probe.start(p.frequencies_hz[i], period_s_, p.settings)) return W::kBadPlan;
  }
  const double limit =
      p.kind == ExcitationKind::kSensitivity ? limits_.max_displacement_m : limits_.max_current_A;
  if (!(p.amplitude > 0.0) || !(p.amplitude <= limit)) return W::kAmplitudeLimit;
  return W::kNone;
}

void ExcitationTest::emit(ExcitationRecord::Type type, ExcitationRecord::Why why, double now_s,
                          supervisor::State state, ExcitationRing* out) noexcept {
  if (out == nullptr) return;
  ExcitationRecord r;
  r.type = type;
  r.why = why;
  r.id = plan_.id;
  r.t_s = now_s;
  r.state = state;
  r.axis = axis_;
  r.index = index_;
  r.amplitude = plan_.amplitude;
  if (type == ExcitationRecord::Type::kPoint) r.correlation = sine_.result();
  (void)out->try_push(r);
}

bool ExcitationTest::start_next() noexcept {
  // From (axis_, index_) on: the next frequency of this axis, else the next axis's first.
  while (axis_ < axes_) {
    if ((plan_.axis_mask >> axis_) & 1U) {
      if (index_ < plan_.frequency_count &&
          sine_.start(plan_.frequencies_hz[index_], period_s_, plan_.settings)) {
        return true;
      }
    }
    ++axis_;
    index_ = 0;
  }
  return false;
}

void ExcitationTest::update(ExcitationPlanBox* plans, const supervisor::Decision& d, double now_s,
                            ExcitationRing* out) noexcept {
  using R = ExcitationRecord;
  if (running_) {
    R::Why stop = R::Why::kNone;
    if (d.state != supervisor::State::kLevitated) {
      stop = R::Why::kLeftLevitated;
    } else if (d.zone >= control::IsoZone::kC) {
      stop = R::Why::kZoneC;
    }
    if (stop != R::Why::kNone) {
      running_ = false;
      emit(R::Type::kStopped, stop, now_s, d.state, out);
    }
  }
  ExcitationPlan next;
  if (plans == nullptr || !plans->try_read(next)) return;
  const R::Why why = check(next, d);
  if (why != R::Why::kNone) {
    const ExcitationPlan kept = plan_;
    plan_.id = next.id;  // the refusal names the plan refused
    emit(R::Type::kRefused, why, now_s, d.state, out);
    plan_ = kept;
    return;
  }
  plan_ = next;
  axis_ = 0;
  index_ = 0;
  running_ = start_next();
  emit(R::Type::kStarted, R::Why::kNone, now_s, d.state, out);
}

void ExcitationTest::add_to_controller_input(control::Measurement& fed) const noexcept {
  if (running_ && plan_.kind == ExcitationKind::kSensitivity) fed.displacement_m[axis_] += value();
}

void ExcitationTest::add_to_current(control::AxisArray& current_A) const noexcept {
  if (running_ && plan_.kind == ExcitationKind::kPlant) current_A[axis_] += value();
}

void ExcitationTest::record(const control::AxisArray& displacement_m,
                            const control::AxisArray& current_A, double now_s,
                            ExcitationRing* out) noexcept {
  if (!running_) return;
  const std::array<double, control::kSineChannels> x{value(), displacement_m[axis_],
                                                     current_A[axis_]};
  if (!sine_.record(x)) return;
  emit(ExcitationRecord::Type::kPoint, ExcitationRecord::Why::kNone, now_s,
       supervisor::State::kLevitated, out);
  ++index_;
  if (!start_next()) {
    running_ = false;
    emit(ExcitationRecord::Type::kFinished, ExcitationRecord::Why::kNone, now_s,
         supervisor::State::kLevitated, out);
  }
}

}  // namespace ambd::daemon
