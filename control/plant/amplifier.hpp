#pragma once
// The power amplifier of one coil axis as the controller sees it: a current-controlled
// amplifier whose closed current loop is a first-order lag, with its current range limited.
#include <algorithm>
#include <cmath>

namespace ambd::plant {

struct AmplifierParams {
  /// tau of i' = (i_ref - i) / tau; 1 / (closed current-loop bandwidth in rad/s) [s].
  double time_constant_s = 1.0 / 3640.0;
  /// Both the accepted reference and the coil current stay within +-current_limit_A [A].
  double current_limit_A = 4.0;
};

/// One amplifier channel. It holds no state: the coil current is part of the plant's state
/// vector so that the integrator advances it together with the rotor. The intended use per
/// control period is: ref = limit_reference(current_ref_A) once (zero-order hold), then
/// current_rate_A_s(i, ref) inside the ODE, then limit_current(i) after each sub-step.
///
/// Saturation: the reference is clamped to the limit, so the lag alone keeps a current that
/// starts inside the range inside it (a first-order lag never overshoots its input, and RK4
/// at h / tau < 0.3 does not either). limit_current() is the backstop against rounding and
/// against a current that was set outside the range by the caller.
class Amplifier {
 public:
  Amplifier() = default;
  explicit Amplifier(const AmplifierParams& params) noexcept
      : inv_tau_per_s_(1.0 / params.time_constant_s), limit_A_(params.current_limit_A) {}

  /// Real-time safe. The reference as the amplifier takes it: clamped to the current limit.
  /// A non-finite reference reads as 0 A (the amplifier's input stage does not pass NaN).
  [[nodiscard]] double limit_reference(double current_ref_A) const noexcept {
    if (std::isnan(current_ref_A)) return 0.0;
    return std::clamp(current_ref_A, -limit_A_, limit_A_);
  }

  /// Real-time safe. di/dt [A/s] for coil current current_A under a reference already passed
  /// through limit_reference(). At the limit, a rate that would push further out is zero.
  [[nodiscard]] double current_rate_A_s(double current_A, double limited_ref_A) const noexcept {
    const double rate = (limited_ref_A - current_A) * inv_tau_per_s_;
    if ((current_A >= limit_A_ && rate > 0.0) || (current_A <= -limit_A_ && rate < 0.0)) {
      return 0.0;
    }
    return rate;
  }

  /// Real-time safe. The coil current clamped to the limit (apply after each sub-step).
  [[nodiscard]] double limit_current(double current_A) const noexcept {
    return std::clamp(current_A, -limit_A_, limit_A_);
  }

  [[nodiscard]] double current_limit_A() const noexcept { return limit_A_; }
  [[nodiscard]] double time_constant_s() const noexcept { return 1.0 / inv_tau_per_s_; }

 private:
  double inv_tau_per_s_ = 3640.0;
  double limit_A_ = 4.0;
};

}  // namespace ambd::plant
