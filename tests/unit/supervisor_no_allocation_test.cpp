// Supervisor::update() runs in the real-time loop: 10^5 periods through every state -- lift,
// compensation with a speed sweep, divergence, retry, alarms, refused commands, a trip, the
// landing, a fault and its reset -- under the allocation counter: not one allocation.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "supervisor_harness.hpp"

namespace ambd::supervisor::test {
namespace {

template <class T>
void escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
}

// The inputs of period k of a scripted run (no allocation here either).
void script(long k, const Decision& last, SupervisorInputs& in) {
  in.command.reset();
  in.harmonic_diverged = false;
  in.sample_stale = false;
  in.displacement_bad = {};
  in.current_saturated = {};
  const long cycle = k % 50000;  // two rounds
  const bool second_round = k >= 50000;
  const double t = static_cast<double>(cycle) * kTs;
  in.speed_valid = true;
  in.measurement.speed_hz = 100.0 + 50.0 * std::sin(t);
  // The rotor follows the reference with a small 1x orbit.
  const double w = 2.0 * std::numbers::pi * in.measurement.speed_hz * t;
  in.measurement.displacement_m[0] = last.position_ref_m[0] + 5e-6 * std::cos(w);
  in.measurement.displacement_m[1] = last.position_ref_m[1] + 5e-6 * std::sin(w);
  in.measurement.current_A = {0.1 * std::cos(w), 0.1 * std::sin(w), 0.0, 0.0};
  if (last.state == State::kIdle && cycle < 10) {
    in.measurement.displacement_m = {0.0, -kClearance_m, 0.0, 0.0};
  }
  switch (cycle) {
    case 1:
      in.command = OperatorCommand::levitate();
      break;
    case 5000:
      in.command = OperatorCommand::set_speed(80.0);
      break;
    case 6000:
      in.command = OperatorCommand::enable_compensation();
      break;
    case 6001:
      in.command = OperatorCommand::reset();  // refused: wrong state
      break;
    case 15000:
      in.harmonic_diverged = true;
      break;
    case 35000:
      if (!second_round) in.overrun_streak = 20;  // trip to landing
      break;
    case 35001:
      in.overrun_streak = 0;
      break;
    case 45000:
      in.command = OperatorCommand::reset();
      break;
    default:
      break;
  }
  // The second round's trip: the x sensor fails (a degraded landing).
  if (second_round && cycle >= 35000 && cycle < 35100) in.displacement_bad[0] = true;
  if (cycle > 20000 && cycle < 20100) in.current_saturated[0] = true;  // an alarm
  if (cycle > 25000 && cycle < 25003) in.sample_stale = true;          // an alarm
  if (cycle > 30000 && cycle < 30050) in.measurement.displacement_m[0] += 0.45 * kClearance_m;
}

TEST(SupervisorRealtime, UpdateDoesNotAllocate) {
  Supervisor sup(test_config());
  SupervisorInputs in;
  Decision last;
  std::array<int, kStateCount> visited{};
  std::size_t events = 0;
  double sink = 0.0;

  const ::ambd::test::AllocationCounter counter;
  for (long k = 0; k < 100000; ++k) {
    script(k, last, in);
    last = sup.update(static_cast<double>(k) * kTs, in);
    visited[static_cast<std::size_t>(last.state)] = 1;
    events += last.events.size();
    sink +=
        last.position_ref_m[1] + last.theta_rad + last.speed_setpoint_hz + last.compensation_weight;
  }
  escape(&sink);
  const std::size_t allocations = counter.allocations();
  const std::size_t deallocations = counter.deallocations();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(deallocations, 0u);
  EXPECT_TRUE(std::isfinite(sink));
  // The run really went through every state and produced events.
  for (std::size_t s = 0; s < kStateCount; ++s) {
    EXPECT_EQ(visited[s], 1) << to_string(static_cast<State>(s));
  }
  EXPECT_GT(events, 20u);
}

}  // namespace
}  // namespace ambd::supervisor::test
