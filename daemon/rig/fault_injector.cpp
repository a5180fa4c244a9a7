#include "daemon/rig/fault_injector.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>

namespace ambd::daemon {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool is_sensor(FaultComponent c) noexcept {
  return c == FaultComponent::kDisplacementSensor || c == FaultComponent::kCurrentSensor ||
         c == FaultComponent::kSpeedSignal;
}

}  // namespace

std::string_view to_string(FaultComponent c) noexcept {
  switch (c) {
    case FaultComponent::kDisplacementSensor:
      return "displacement_sensor";
    case FaultComponent::kCurrentSensor:
      return "current_sensor";
    case FaultComponent::kSpeedSignal:
      return "speed_signal";
    case FaultComponent::kAmplifier:
      return "amplifier";
    case FaultComponent::kUnbalance:
      return "unbalance";
    case FaultComponent::kLoop:
      return "loop";
  }
  return "invalid";
}

std::string_view to_string(FaultKind k) noexcept {
  switch (k) {
    case FaultKind::kOff:
      return "off";
    case FaultKind::kStuck:
      return "stuck";
    case FaultKind::kGarbage:
      return "garbage";
    case FaultKind::kNoise:
      return "noise";
    case FaultKind::kDelayed:
      return "delayed";
    case FaultKind::kIntermittent:
      return "intermittent";
    case FaultKind::kSaturation:
      return "saturation";
    case FaultKind::kStep:
      return "step";
    case FaultKind::kOverrun:
      return "overrun";
    case FaultKind::kStall:
      return "stall";
  }
  return "invalid";
}

std::string fault_problem(const FaultSpec& f, std::size_t axes) {
  const std::string what =
      std::string(to_string(f.component)) + " " + std::string(to_string(f.kind));
  if (!(std::isfinite(f.t_s) && f.t_s >= 0.0)) return what + ": t_s must be finite and >= 0";
  if (!(f.duration_s > 0.0)) return what + ": duration_s must be > 0";
  using K = FaultKind;
  bool applies = false;
  switch (f.component) {
    case FaultComponent::kDisplacementSensor:
    case FaultComponent::kCurrentSensor:
    case FaultComponent::kSpeedSignal:
      applies = f.kind == K::kOff || f.kind == K::kStuck || f.kind == K::kGarbage ||
                f.kind == K::kNoise || f.kind == K::kDelayed || f.kind == K::kIntermittent;
      break;
    case FaultComponent::kAmplifier:
      applies = f.kind == K::kOff || f.kind == K::kSaturation || f.kind == K::kIntermittent;
      break;
    case FaultComponent::kUnbalance:
      applies = f.kind == K::kStep;
      break;
    case FaultComponent::kLoop:
      applies = f.kind == K::kOverrun || f.kind == K::kStall;
      break;
  }
  if (!applies) return what + ": this kind does not apply to this component";
  const bool per_axis = f.component == FaultComponent::kDisplacementSensor ||
                        f.component == FaultComponent::kCurrentSensor ||
                        f.component == FaultComponent::kAmplifier;
  if (per_axis && f.axis >= axes) return what + ": axis beyond the plant's axes";
  if (f.kind == K::kGarbage && !std::isnan(f.value) && !(std::isfinite(f.value) && f.value > 0.0))
    return what + ": value must be > 0 (or absent: NaN)";
  if (f.kind == K::kNoise && !(std::isfinite(f.sigma) && f.sigma > 0.0))
    return what + ": sigma must be > 0";
  if (f.kind == K::kDelayed && (f.delay_samples < 1 || f.delay_samples > kMaxFaultDelaySamples))
    return what + ": delay_samples must be in [1, " + std::to_string(kMaxFaultDelaySamples) + "]";
  if (f.kind == K::kIntermittent &&
      !(std::isfinite(f.period_s) && f.period_s > 0.0 && f.duty > 0.0 && f.duty < 1.0))
    return what + ": period_s must be > 0 and duty in (0, 1)";
  if (f.kind == K::kSaturation && !(std::isfinite(f.limit_A) && f.limit_A >= 0.0))
    return what + ": limit_A must be >= 0";
  if (f.kind == K::kStep &&
      !(std::isfinite(f.eccentricity_m) && f.eccentricity_m > 0.0 && std::isfinite(f.phase_rad)))
    return what + ": eccentricity_m must be > 0 and phase finite";
  if (f.kind == K::kOverrun && !(std::isfinite(f.extra_s) && f.extra_s > 0.0 && f.extra_s < 1.0))
    return what + ": extra_s must be in (0, 1)";
  if (f.kind == K::kStall && !std::isfinite(f.duration_s))
    return what + ": a stall needs a finite duration_s";
  return {};
}

FaultInjector::FaultInjector(const std::vector<FaultSpec>& faults, std::size_t axes,
                             std::uint64_t seed)
    : axes_(axes), normal_(seed ^ 0x9e3779b97f4a7c15ULL), uniform_(seed + 1) {
  if (faults.size() > kMaxFaults) {
    throw std::invalid_argument("fault injection: at most " + std::to_string(kMaxFaults) +
                                " faults");
  }
  faults_.reserve(faults.size());
  for (const FaultSpec& f : faults) {
    if (const std::string p = fault_problem(f, axes); !p.empty()) {
      throw std::invalid_argument("fault injection: " + p);
    }
    Slot s;
    s.spec = f;
    if (f.kind == FaultKind::kDelayed) s.history.assign(f.delay_samples, kNaN);
    faults_.push_back(std::move(s));
  }
}

void FaultInjector::begin_period(double t_s) noexcept {
  std::complex<double> added{};
  loop_extra_s_ = 0.0;
  stalled_ = false;
  for (Slot& s : faults_) {
    s.was_active = s.active;
    s.active = s.spec.active_at(t_s);
    s.t_s = t_s;
    if (!s.active) s.captured = false;
    if (!s.active) continue;
    switch (s.spec.component) {
      case FaultComponent::kUnbalance:
        added += std::polar(s.spec.eccentricity_m, s.spec.phase_rad);
        break;
      case FaultComponent::kLoop:
        if (s.spec.kind == FaultKind::kOverrun) loop_extra_s_ += s.spec.extra_s;
        if (s.spec.kind == FaultKind::kStall) stalled_ = true;
        break;
      default:
        break;
    }
  }
  const double e = std::abs(added);
  const double phase = e > 0.0 ? std::arg(added) : 0.0;
  unbalance_.changed = e != unbalance_.eccentricity_m || phase != unbalance_.phase_rad;
  unbalance_.eccentricity_m = e;
  unbalance_.phase_rad = phase;
}

double* FaultInjector::channel(control::Measurement& m, const FaultSpec& f) noexcept {
  switch (f.component) {
    case FaultComponent::kDisplacementSensor:
      return &m.displacement_m[f.axis];
    case FaultComponent::kCurrentSensor:
      return &m.current_A[f.axis];
    case FaultComponent::kSpeedSignal:
      return &m.speed_hz;
    default:
      return nullptr;
  }
}

bool FaultInjector::out_phase(const Slot& s) noexcept {
  const double into = std::fmod(s.t_s - s.spec.t_s, s.spec.period_s);
  return into < s.spec.duty * s.spec.period_s;
}

double FaultInjector::garbage(const FaultSpec& f) noexcept {
  if (std::isnan(f.value)) return kNaN;
  std::uniform_real_distribution<double> u(-f.value, f.value);
  return u(uniform_);
}

void FaultInjector::corrupt(control::Measurement& m) noexcept {
  for (Slot& s : faults_) {
    if (!is_sensor(s.spec.component)) continue;
    double* x = channel(m, s.spec);
    const double healthy = *x;
    if (s.spec.kind == FaultKind::kDelayed) {
      // The history runs whether the fault is active or not, so the delay is full at onset.
      double& slot = s.history[s.next];
      const double old = slot;
      slot = healthy;
      s.next = (s.next + 1) % s.history.size();
      if (s.active) *x = std::isnan(old) ? healthy : old;
      continue;
    }
    if (!s.active) continue;
    const double off = s.spec.component == FaultComponent::kSpeedSignal ? kNaN : 0.0;
    switch (s.spec.kind) {
      case FaultKind::kOff:
        *x = off;
        break;
      case FaultKind::kStuck:
        if (!s.captured) {
          s.stuck = healthy;
          s.captured = true;
        }
        *x = s.stuck;
        break;
      case FaultKind::kGarbage:
        *x = garbage(s.spec);
        break;
      case FaultKind::kNoise:
        *x = healthy + s.spec.sigma * normal_();
        break;
      case FaultKind::kIntermittent:
        if (out_phase(s)) *x = off;
        break;
      default:
        break;
    }
  }
}

void FaultInjector::corrupt_command(control::AxisArray& current_ref_A) noexcept {
  for (const Slot& s : faults_) {
    if (!s.active || s.spec.component != FaultComponent::kAmplifier) continue;
    double& i = current_ref_A[s.spec.axis];
    switch (s.spec.kind) {
      case FaultKind::kOff:
        i = 0.0;
        break;
      case FaultKind::kSaturation:
        i = std::clamp(i, -s.spec.limit_A, s.spec.limit_A);
        break;
      case FaultKind::kIntermittent:
        if (out_phase(s)) i = 0.0;
        break;
      default:
        break;
    }
  }
}

}  // namespace ambd::daemon
