#pragma once
// CLOCK_MONOTONIC, the daemon's one clock for timing: the RT loop's deadlines and latencies,
// the sim rig's busy-wait for loop faults, the records' loop time -> wall time. It lives in the
// lowest room that reads a clock (a rig timestamps its samples), so that all of them share it.
// Real-time safe: clock_gettime on CLOCK_MONOTONIC neither blocks nor allocates.
#include <time.h>
#include <cstdint>

namespace ambd::daemon {

[[nodiscard]] inline timespec monotonic_now() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t;
}

/// A timespec in seconds.
[[nodiscard]] inline double seconds_of(const timespec& t) noexcept {
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

/// CLOCK_MONOTONIC now [ns]: the CAN links' and the CAN rig's deadlines and receive times.
[[nodiscard]] inline std::int64_t monotonic_ns() noexcept {
  const timespec t = monotonic_now();
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

/// CLOCK_MONOTONIC now [s].
[[nodiscard]] inline double monotonic_s() noexcept {
  return seconds_of(monotonic_now());
}

}  // namespace ambd::daemon
