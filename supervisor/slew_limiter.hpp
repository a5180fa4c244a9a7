#pragma once
// Moves a value towards its target at no more than a given rate: the motor speed setpoint
// under the acceleration limit, and the fade of the harmonic output.
namespace ambd::supervisor {

/// Real-time safe: value moved towards target by at most rate * dt_s (rate finite and >= 0,
/// dt_s >= 0).
[[nodiscard]] inline double slew(double value, double target, double rate, double dt_s) noexcept {
  const double step = rate * dt_s;
  const double gap = target - value;
  if (gap > step) return value + step;
  if (gap < -step) return value - step;
  return target;
}

}  // namespace ambd::supervisor
