#pragma once
// A test bench for the supervisor: an injected clock stepped in whole periods, inputs that
// persist from period to period, and a rotor that (optionally) follows the reference exactly.
// Tests stay plant-free: what the supervisor decides depends only on what it is shown.
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "supervisor/supervisor.hpp"

namespace ambd::supervisor::test {

inline constexpr double kTs = 1e-4;             // 10 kHz
inline constexpr double kClearance_m = 250e-6;  // paper A's touchdown clearance
inline constexpr double kScheduleLowHz = 50.0;  // the test schedule's range
inline constexpr double kScheduleHighHz = 350.0;

/// The defaults, a small analytic schedule, a speed-band retry policy with short times.
inline SupervisorConfig test_config() {
  SupervisorConfig c;
  c.axes = 2;
  c.min_clearance_m = kClearance_m;
  c.compensation.theta_schedule = {{kScheduleLowHz, -1.0}, {150.0, -0.5}, {kScheduleHighHz, 0.5}};
  c.retry.policy = RetryPolicy::kSpeedBand;
  c.retry.band_hz = 10.0;
  c.retry.delay_s = 0.2;
  c.retry.max_retries = 2;
  return c;
}

class Bench {
 public:
  explicit Bench(const SupervisorConfig& config = test_config()) : sup(config) { rest_on_ring(); }

  /// The rotor resting on the touchdown ring: y = -clearance.
  void rest_on_ring() {
    follow = false;
    in.measurement.displacement_m = {0.0, -kClearance_m, 0.0, 0.0};
  }
  /// A valid speed signal at speed_hz.
  void spin(double speed_hz) {
    in.measurement.speed_hz = speed_hz;
    in.speed_valid = true;
  }

  /// One period: the clock advances by kTs, the rotor follows the last reference (if follow),
  /// the command (if any) is consumed.
  Decision step() {
    ++k;
    if (follow) {
      for (std::size_t a = 0; a < 2; ++a) {
        in.measurement.displacement_m[a] = last.position_ref_m[a] + offset_m[a];
      }
    }
    last = sup.update(now(), in);
    in.command.reset();
    for (const Event& e : last.events) log.push_back(e);
    return last;
  }
  Decision command(const OperatorCommand& c) {
    in.command = c;
    return step();
  }
  /// Steps for duration_s (rounded to whole periods).
  Decision run_for(double duration_s) {
    const long n = std::lround(duration_s / kTs);
    for (long i = 0; i < n; ++i) step();
    return last;
  }
  /// Steps until the state differs from the present one, at most max_s; true if it changed.
  bool run_until_state_changes(double max_s) {
    const State s = sup.state();
    const long n = std::lround(max_s / kTs);
    for (long i = 0; i < n; ++i) {
      if (step().state != s) return true;
    }
    return false;
  }
  bool run_until_state(State target, double max_s) {
    const long n = std::lround(max_s / kTs);
    for (long i = 0; i < n && sup.state() != target; ++i) step();
    return sup.state() == target;
  }

  /// Idle -> levitating -> levitated with a rotor that tracks the reference.
  void levitate() {
    command(OperatorCommand::levitate());
    follow = true;
    ASSERT_TRUE(run_until_state(State::kLevitated, 2.0));
  }
  /// ... -> compensating at speed_hz.
  void compensate(double speed_hz = 200.0) {
    levitate();
    spin(speed_hz);
    step();
    ASSERT_EQ(command(OperatorCommand::enable_compensation()).state, State::kCompensating);
  }
  /// ... -> fallback (one period of the divergence flag).
  void fall_back(double speed_hz = 200.0) {
    compensate(speed_hz);
    in.harmonic_diverged = true;
    ASSERT_EQ(step().state, State::kFallback);
    in.harmonic_diverged = false;  // the controller would keep it latched; irrelevant here
  }
  /// ... -> faulted by a stale sensor.
  void fault() {
    levitate();
    in.sample_stale = true;
    ASSERT_TRUE(run_until_state(State::kFaulted, 0.1));
    in.sample_stale = false;
  }

  [[nodiscard]] double now() const { return static_cast<double>(k) * kTs; }

  /// Events of type `type` (and reason, if given) in the log.
  [[nodiscard]] std::vector<Event> events(EventType type, Reason reason = Reason::kNone) const {
    std::vector<Event> out;
    for (const Event& e : log) {
      if (e.type == type && (reason == Reason::kNone || e.reason == reason)) out.push_back(e);
    }
    return out;
  }

  Supervisor sup;
  SupervisorInputs in{};
  Decision last{};
  std::vector<Event> log;
  bool follow = false;
  control::AxisArray offset_m{};  // added to the followed reference
  long k = 0;
};

inline double deg(double d) {
  return d * std::numbers::pi / 180.0;
}

}  // namespace ambd::supervisor::test
