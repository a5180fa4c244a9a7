// The motor speed setpoint: the operator's target reached under the acceleration limit, only
// while levitated, and back to zero on landing or a fault.
#include <cmath>

#include <gtest/gtest.h>

#include "supervisor_harness.hpp"

namespace ambd::supervisor::test {
namespace {

TEST(SupervisorSpeed, TheSetpointRampsAtTheAccelerationLimit) {
  Bench b;
  const double accel = b.sup.config().speed.max_accel_hz_per_s;  // 10 Hz/s
  ASSERT_NO_FATAL_FAILURE(b.levitate());
  const Decision d = b.command(OperatorCommand::set_speed(25.0, 11));
  const double t0 = b.now() - kTs;  // the command period already moved the setpoint
  ASSERT_TRUE(d.reply->accepted);
  EXPECT_EQ(d.state, State::kLevitated);
  EXPECT_NEAR(d.speed_setpoint_hz, accel * kTs, 1e-12);
  const auto accepted = b.events(EventType::kCommandAccepted, Reason::kSetSpeedCommand);
  ASSERT_EQ(accepted.size(), 1u);
  EXPECT_EQ(accepted[0].value, 25.0);
  for (double t : {0.5, 1.0, 2.0}) {
    b.run_for(t0 + t - b.now());
    EXPECT_NEAR(b.last.speed_setpoint_hz, accel * t, 1e-9) << t;
  }
  b.run_for(t0 + 2.5 - b.now());
  EXPECT_NEAR(b.last.speed_setpoint_hz, 25.0, 1e-9);
  b.run_for(1.0);
  EXPECT_EQ(b.last.speed_setpoint_hz, 25.0);  // holds at the target

  // Down as well as up, at the same limit.
  b.command(OperatorCommand::set_speed(20.0));
  b.run_for(0.25 - kTs);
  EXPECT_NEAR(b.last.speed_setpoint_hz, 25.0 - accel * 0.25, 1e-9);
}

TEST(SupervisorSpeed, SetSpeedIsRefusedOutsideItsLimitsOrWhileNotLevitated) {
  Bench b;
  EXPECT_EQ(b.command(OperatorCommand::set_speed(10.0)).reply->reason, Reason::kWrongState);
  ASSERT_NO_FATAL_FAILURE(b.levitate());
  const double max_hz = b.sup.config().speed.max_hz;
  for (double hz : {-1.0, max_hz + 1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    const Decision d = b.command(OperatorCommand::set_speed(hz));
    EXPECT_FALSE(d.reply->accepted) << hz;
    EXPECT_EQ(d.reply->reason, Reason::kSpeedOutOfRange) << hz;
    EXPECT_EQ(d.speed_setpoint_hz, 0.0);
  }
  EXPECT_TRUE(b.command(OperatorCommand::set_speed(max_hz)).reply->accepted);
}

TEST(SupervisorSpeed, LandingSpinsDownAndTheTargetDoesNotComeBack) {
  Bench b;
  const double accel = b.sup.config().speed.max_accel_hz_per_s;
  ASSERT_NO_FATAL_FAILURE(b.levitate());
  b.command(OperatorCommand::set_speed(100.0));
  b.run_for(3.0);
  const double before = b.last.speed_setpoint_hz;
  EXPECT_NEAR(before, 30.0, 0.002);
  b.command(OperatorCommand::land());
  b.run_for(0.1);
  EXPECT_NEAR(b.last.speed_setpoint_hz, before - accel * (0.1 + kTs), 1e-6);  // + the land period
  ASSERT_TRUE(b.run_until_state(State::kIdle, 1.0));
  b.command(OperatorCommand::levitate());
  b.follow = true;
  ASSERT_TRUE(b.run_until_state(State::kLevitated, 2.0));
  b.run_for(5.0);
  EXPECT_EQ(b.last.speed_setpoint_hz, 0.0);  // a new levitation starts from standstill
}

TEST(SupervisorSpeed, AFaultSpinsDownToo) {
  Bench b;
  ASSERT_NO_FATAL_FAILURE(b.compensate());
  b.command(OperatorCommand::set_speed(200.0));
  b.run_for(1.0);
  EXPECT_NEAR(b.last.speed_setpoint_hz, 10.0, 0.002);
  b.in.sample_stale = true;
  ASSERT_TRUE(b.run_until_state(State::kFaulted, 0.1));
  const double at_fault = b.last.speed_setpoint_hz;
  b.run_for(0.5);
  EXPECT_NEAR(b.last.speed_setpoint_hz, at_fault - 5.0, 1e-6);
}

}  // namespace
}  // namespace ambd::supervisor::test
