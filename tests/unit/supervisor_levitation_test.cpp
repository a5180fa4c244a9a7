// Levitation and landing: the reference ramps, the timeout, the refusals, and the rule that a
// start is always idle.
#include <cmath>

#include <gtest/gtest.h>

#include "supervisor_harness.hpp"

namespace ambd::supervisor::test {
namespace {

TEST(SupervisorLevitation, ARestartComesUpIdleAndStaysThere) {
  // As if the daemon restarted under a levitated, spinning rotor: nothing makes it levitate.
  Bench b;
  b.in.measurement.displacement_m = {1e-6, -2e-6, 0.0, 0.0};
  b.spin(200.0);
  const Decision first = b.step();
  EXPECT_EQ(first.state, State::kIdle);
  EXPECT_FALSE(first.coils_on);
  EXPECT_EQ(first.mode, ControllerMode::kOff);
  EXPECT_EQ(first.speed_setpoint_hz, 0.0);
  b.run_for(2.0);
  EXPECT_EQ(b.sup.state(), State::kIdle);
  EXPECT_FALSE(b.last.coils_on);
  EXPECT_TRUE(b.events(EventType::kTransition).empty());
}

TEST(SupervisorLevitation, TheReferenceRampsLinearlyFromTheTouchdownPositionToTheCentre) {
  Bench b;
  const SupervisorConfig& c = b.sup.config();
  b.in.measurement.displacement_m = {20e-6, -240e-6, 0.0, 0.0};  // where the rotor rests
  const Decision d0 = b.command(OperatorCommand::levitate(3));
  const double t0 = b.now();
  ASSERT_TRUE(d0.reply && d0.reply->accepted);
  EXPECT_EQ(d0.state, State::kLevitating);
  EXPECT_TRUE(d0.coils_on);
  EXPECT_EQ(d0.mode, ControllerMode::kPid);
  EXPECT_TRUE(d0.reset_controller);
  EXPECT_DOUBLE_EQ(d0.position_ref_m[0], 20e-6);
  EXPECT_DOUBLE_EQ(d0.position_ref_m[1], -240e-6);

  b.follow = true;
  const Decision d1 = b.step();
  EXPECT_FALSE(d1.reset_controller);  // one period only
  for (double frac : {0.25, 0.5, 0.9}) {
    b.run_for(t0 + frac * c.levitation.ramp_s - b.now());
    const double p = (b.now() - t0) / c.levitation.ramp_s;
    EXPECT_NEAR(b.last.position_ref_m[0], 20e-6 * (1.0 - p), 1e-15);
    EXPECT_NEAR(b.last.position_ref_m[1], -240e-6 * (1.0 - p), 1e-15);
    EXPECT_EQ(b.last.state, State::kLevitating);
  }
  b.run_for(t0 + c.levitation.ramp_s - b.now());
  EXPECT_EQ(b.last.position_ref_m[0], 0.0);
  EXPECT_EQ(b.last.position_ref_m[1], 0.0);
  // Levitated once centred for settle_s after the ramp.
  ASSERT_TRUE(b.run_until_state(State::kLevitated, 1.0));
  EXPECT_NEAR(b.now() - t0, c.levitation.ramp_s + c.levitation.settle_s, 2 * kTs);
  const auto done = b.events(EventType::kTransition, Reason::kLevitationComplete);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].from, State::kLevitating);
}

TEST(SupervisorLevitation, NotCentredByTheTimeoutTripsToLandingThenFaulted) {
  Bench b;
  const SupervisorConfig& c = b.sup.config();
  b.command(OperatorCommand::levitate());
  const double t0 = b.now();
  // The rotor lifts only half-way: outside centred_fraction.
  b.in.measurement.displacement_m = {0.0, -0.5 * kClearance_m, 0.0, 0.0};
  ASSERT_TRUE(b.run_until_state(State::kLanding, 2.0));
  EXPECT_NEAR(b.now() - t0, c.levitation.ramp_s + c.levitation.timeout_s, 2 * kTs);
  EXPECT_EQ(b.last.latched_trip, Reason::kLevitationTimeout);
  const auto trip = b.events(EventType::kTransition, Reason::kLevitationTimeout);
  ASSERT_EQ(trip.size(), 1u);
  EXPECT_DOUBLE_EQ(trip[0].value, 0.5);  // how far off centre, as a fraction of the clearance
  // The landing ramps from the centre (where the reference was) to the touchdown position.
  const double t_land = b.now();
  EXPECT_NEAR(b.last.position_ref_m[1], 0.0, 1e-12);
  b.run_for(0.5 * c.land_ramp_s);
  EXPECT_NEAR(b.last.position_ref_m[1], -kClearance_m * (b.now() - t_land) / c.land_ramp_s, 1e-12);
  ASSERT_TRUE(b.run_until_state(State::kFaulted, 1.0));
  EXPECT_NEAR(b.now() - t_land, c.land_ramp_s, 2 * kTs);
  EXPECT_FALSE(b.last.coils_on);
  EXPECT_EQ(b.last.mode, ControllerMode::kOff);
  EXPECT_EQ(b.last.latched_trip, Reason::kLevitationTimeout);
}

TEST(SupervisorLevitation, LevitateIsRefusedOnABadOrImplausibleSensor) {
  Bench b;
  b.in.sample_stale = true;
  Decision d = b.command(OperatorCommand::levitate(1));
  ASSERT_TRUE(d.reply);
  EXPECT_FALSE(d.reply->accepted);
  EXPECT_EQ(d.reply->reason, Reason::kSensorInvalid);

  b.in.sample_stale = false;
  b.in.measurement.displacement_m[0] = std::nan("");
  d = b.command(OperatorCommand::levitate(2));
  EXPECT_EQ(d.reply->reason, Reason::kSensorInvalid);

  b.in.measurement.displacement_m = {0.0, -2.0 * kClearance_m, 0.0, 0.0};  // beyond the ring
  d = b.command(OperatorCommand::levitate(3));
  EXPECT_EQ(d.reply->reason, Reason::kSensorInvalid);

  b.in.measurement.current_A[1] = std::numeric_limits<double>::infinity();
  b.rest_on_ring();
  d = b.command(OperatorCommand::levitate(4));
  EXPECT_EQ(d.reply->reason, Reason::kSensorInvalid);
  EXPECT_EQ(b.sup.state(), State::kIdle);

  b.in.measurement.current_A[1] = 0.0;
  d = b.command(OperatorCommand::levitate(5));
  EXPECT_TRUE(d.reply->accepted);
  EXPECT_EQ(b.events(EventType::kCommandRefused, Reason::kSensorInvalid).size(), 4u);
}

TEST(SupervisorLevitation, LandingRampsToTheTouchdownPositionThenCoilsOffInIdle) {
  Bench b;
  const SupervisorConfig& c = b.sup.config();
  b.in.measurement.displacement_m = {10e-6, -245e-6, 0.0, 0.0};
  ASSERT_NO_FATAL_FAILURE(b.levitate());
  const Decision d0 = b.command(OperatorCommand::land());
  const double t0 = b.now();
  EXPECT_EQ(d0.state, State::kLanding);
  EXPECT_TRUE(d0.coils_on);
  EXPECT_EQ(d0.mode, ControllerMode::kPid);
  EXPECT_EQ(d0.latched_trip, Reason::kNone);
  b.run_for(0.4 * c.land_ramp_s);
  const double p = (b.now() - t0) / c.land_ramp_s;
  EXPECT_NEAR(b.last.position_ref_m[0], 10e-6 * p, 1e-15);
  EXPECT_NEAR(b.last.position_ref_m[1], -245e-6 * p, 1e-15);
  ASSERT_TRUE(b.run_until_state(State::kIdle, 1.0));
  EXPECT_NEAR(b.now() - t0, c.land_ramp_s, 2 * kTs);
  EXPECT_FALSE(b.last.coils_on);
  EXPECT_EQ(b.last.latched_trip, Reason::kNone);
  ASSERT_EQ(b.events(EventType::kTransition, Reason::kLandingComplete).size(), 1u);
  // And it can levitate again at once: an operator landing is no fault.
  EXPECT_TRUE(b.command(OperatorCommand::levitate()).reply->accepted);
}

TEST(SupervisorLevitation, LandingDuringTheLiftRampsDownFromWhereTheReferenceWas) {
  Bench b;
  const SupervisorConfig& c = b.sup.config();
  b.command(OperatorCommand::levitate());
  b.follow = true;
  b.run_for(0.5 * c.levitation.ramp_s - kTs);
  const double ref_y = b.last.position_ref_m[1];
  EXPECT_NEAR(ref_y, -0.5 * kClearance_m, 1.01 * kClearance_m * kTs / c.levitation.ramp_s);
  const Decision d = b.command(OperatorCommand::land());
  EXPECT_EQ(d.state, State::kLanding);
  // Continuous: the landing starts at the lift's reference of this period.
  EXPECT_NEAR(d.position_ref_m[1], ref_y, kClearance_m * kTs / c.levitation.ramp_s + 1e-15);
  ASSERT_TRUE(b.run_until_state(State::kIdle, 1.0));
}

TEST(SupervisorLevitation, ASecondLevitateOrLandIsRefused) {
  Bench b;
  ASSERT_NO_FATAL_FAILURE(b.levitate());
  EXPECT_EQ(b.command(OperatorCommand::levitate()).reply->reason, Reason::kWrongState);
  b.command(OperatorCommand::land());
  EXPECT_EQ(b.command(OperatorCommand::land()).reply->reason, Reason::kWrongState);
  EXPECT_EQ(b.command(OperatorCommand::levitate()).reply->reason, Reason::kWrongState);
  EXPECT_EQ(b.sup.state(), State::kLanding);
}

// The clock is injected: a non-finite or earlier time is held, so no dwell or ramp moves.
TEST(SupervisorLevitation, ANonFiniteOrBackwardClockIsHeld) {
  Supervisor sup(test_config());
  SupervisorInputs in;
  in.measurement.displacement_m = {0.0, -kClearance_m, 0.0, 0.0};
  in.command = OperatorCommand::levitate();
  Decision d = sup.update(1.0, in);
  in.command.reset();
  ASSERT_EQ(d.state, State::kLevitating);
  d = sup.update(1.1, in);
  EXPECT_DOUBLE_EQ(d.position_ref_m[1],
                   -kClearance_m * (1.0 - 0.1 / sup.config().levitation.ramp_s));
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(), 0.5, 1.05}) {
    d = sup.update(bad, in);
    EXPECT_EQ(d.t_s, 1.1) << bad;
    EXPECT_DOUBLE_EQ(d.position_ref_m[1],
                     -kClearance_m * (1.0 - 0.1 / sup.config().levitation.ramp_s))
        << bad;
  }
  d = sup.update(1.2, in);
  EXPECT_DOUBLE_EQ(d.position_ref_m[1],
                   -kClearance_m * (1.0 - 0.2 / sup.config().levitation.ramp_s));
}

}  // namespace
}  // namespace ambd::supervisor::test
