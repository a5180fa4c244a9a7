#pragma once
// The injected clock is a double in seconds; a sum of periods is not exact in binary (0.1 ms
// is no binary fraction), so "t >= deadline" could land one period late at random. Times
// closer than the clock's resolution count as equal.
namespace ambd::supervisor {

inline constexpr double kClockResolution_s = 1e-9;

/// t_s has reached deadline_s (to the clock's resolution).
[[nodiscard]] constexpr bool reached(double t_s, double deadline_s) noexcept {
  return t_s >= deadline_s - kClockResolution_s;
}

}  // namespace ambd::supervisor
