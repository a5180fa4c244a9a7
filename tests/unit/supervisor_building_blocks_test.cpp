// The supervisor's small parts on their own: dwell timers, alarm latches, the windowed peak,
// the reference ramp, the slew limiter, the theta schedule, the config validator, and the
// event text for the logger.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "supervisor/alarm_latch.hpp"
#include "supervisor/config.hpp"
#include "supervisor/dwell_timer.hpp"
#include "supervisor/event.hpp"
#include "supervisor/operator_command.hpp"
#include "supervisor/reference_ramp.hpp"
#include "supervisor/slew_limiter.hpp"
#include "supervisor/theta_schedule.hpp"
#include "supervisor/window_peak.hpp"

namespace ambd::supervisor {
namespace {

TEST(SupervisorDwellTimer, HoldsOnlyAfterTheConditionHeldContinuously) {
  DwellTimer t;
  EXPECT_FALSE(t.held_for(0.0, 0.0));
  t.update(true, 1.0);
  EXPECT_TRUE(t.held_for(0.0, 1.0));
  EXPECT_FALSE(t.held_for(0.5, 1.4));
  t.update(true, 1.3);  // does not restart
  EXPECT_TRUE(t.held_for(0.5, 1.5));
  EXPECT_DOUBLE_EQ(t.elapsed_s(1.5), 0.5);
  t.update(false, 1.6);
  EXPECT_FALSE(t.held_for(0.0, 1.6));
  t.update(true, 2.0);
  EXPECT_FALSE(t.held_for(0.5, 2.4));
  // Ten 0.1 ms periods make 1 ms though 10 * 1e-4 != 1e-3 in binary.
  DwellTimer p;
  double now = 0.0;
  p.update(true, now);
  for (int i = 0; i < 10; ++i) now += 1e-4;
  EXPECT_TRUE(p.held_for(1e-3, now));
}

TEST(SupervisorAlarmLatch, RaisesAtOnceAndClearsAfterTheClearTime) {
  AlarmLatch a;
  EXPECT_EQ(a.update(false, 0.0, 0.1), AlarmChange::kNone);
  EXPECT_EQ(a.update(true, 1.0, 0.1), AlarmChange::kRaised);
  EXPECT_EQ(a.update(true, 1.05, 0.1), AlarmChange::kNone);
  EXPECT_EQ(a.update(false, 1.1, 0.1), AlarmChange::kNone);
  EXPECT_EQ(a.update(true, 1.12, 0.1), AlarmChange::kNone);  // back before clearing
  EXPECT_EQ(a.update(false, 1.2, 0.1), AlarmChange::kNone);
  EXPECT_EQ(a.update(false, 1.22, 0.1), AlarmChange::kCleared);
  EXPECT_FALSE(a.active());
  EXPECT_EQ(a.update(true, 2.0, 0.0), AlarmChange::kRaised);
  EXPECT_EQ(a.update(false, 2.0, 0.0), AlarmChange::kCleared);
}

TEST(SupervisorWindowPeak, CoversOneToTwoWindowsOfHistory) {
  WindowPeak p(0.01);
  p.push(5.0, 0.0);
  p.push(1.0, 0.005);
  EXPECT_EQ(p.peak(), 5.0);
  p.push(1.0, 0.0101);  // new bucket: the old one is still counted
  EXPECT_EQ(p.peak(), 5.0);
  p.push(2.0, 0.015);
  p.push(1.0, 0.0202);  // the 5 has left
  EXPECT_EQ(p.peak(), 2.0);
  p.push(0.5, 0.05);  // a gap longer than two windows forgets everything
  EXPECT_EQ(p.peak(), 0.5);
  p.reset();
  EXPECT_EQ(p.peak(), 0.0);
}

TEST(SupervisorReferenceRamp, IsLinearAndClamped) {
  ReferenceRamp r;
  r.start({1.0, -2.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0}, 10.0, 2.0);
  EXPECT_EQ(r.at(9.0)[0], 1.0);
  EXPECT_DOUBLE_EQ(r.at(10.5)[0], 0.75);
  EXPECT_DOUBLE_EQ(r.at(11.0)[1], -1.0);
  EXPECT_EQ(r.at(13.0)[1], 0.0);
  EXPECT_FALSE(r.done(11.9));
  EXPECT_TRUE(r.done(12.0));
}

TEST(SupervisorReferenceRamp, AHeldAxisStaysAtItsValueThroughTheRamp) {
  // The plain simulator's static reference on one axis (set_reference) during a levitation.
  ReferenceRamp r;
  r.start({1.0, -2.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0}, 10.0, 2.0);
  r.hold_axis(1, 5e-6);
  EXPECT_DOUBLE_EQ(r.at(10.5)[0], 0.75);  // the other axes ramp on
  EXPECT_EQ(r.at(9.0)[1], 5e-6);
  EXPECT_EQ(r.at(11.0)[1], 5e-6);
  EXPECT_EQ(r.at(13.0)[1], 5e-6);
  r.start({1.0, -2.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0}, 20.0, 2.0);  // a new ramp drops it
  EXPECT_DOUBLE_EQ(r.at(21.0)[1], -1.0);
}

TEST(SupervisorSlew, MovesAtMostRateTimesDt) {
  EXPECT_DOUBLE_EQ(slew(0.0, 10.0, 2.0, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(slew(10.0, 0.0, 2.0, 0.5), 9.0);
  EXPECT_DOUBLE_EQ(slew(9.5, 10.0, 2.0, 0.5), 10.0);
  EXPECT_DOUBLE_EQ(slew(3.0, 10.0, 2.0, 0.0), 3.0);
}

TEST(SupervisorThetaSchedule, InterpolatesInsideAndRefusesOutside) {
  const std::vector<SchedulePoint> pts = {{50.0, -2.0}, {100.0, -1.0}, {400.0, 0.5}};
  const ThetaSchedule s(pts);
  EXPECT_DOUBLE_EQ(*s.theta_at(50.0), -2.0);
  EXPECT_DOUBLE_EQ(*s.theta_at(75.0), -1.5);
  EXPECT_DOUBLE_EQ(*s.theta_at(100.0), -1.0);
  EXPECT_DOUBLE_EQ(*s.theta_at(250.0), -0.25);
  EXPECT_DOUBLE_EQ(*s.theta_at(400.0), 0.5);
  EXPECT_FALSE(s.theta_at(49.999).has_value());
  EXPECT_FALSE(s.theta_at(400.001).has_value());
  EXPECT_FALSE(s.theta_at(std::nan("")).has_value());
  EXPECT_FALSE(ThetaSchedule(std::vector<SchedulePoint>{}).theta_at(100.0).has_value());
}

TEST(SupervisorThetaSchedule, ConicalPhasesInterpolateBesideTheta) {
  const std::vector<SchedulePoint> pts = {{50.0, -2.0, true, 0.5}, {150.0, -1.0, true, 1.5}};
  const ThetaSchedule s(pts);
  EXPECT_TRUE(s.has_conical());
  EXPECT_DOUBLE_EQ(*s.theta_at(100.0), -1.5);
  EXPECT_DOUBLE_EQ(*s.conical_theta_at(100.0), 1.0);
  EXPECT_DOUBLE_EQ(*s.conical_theta_at(150.0), 1.5);
  EXPECT_FALSE(s.conical_theta_at(150.001).has_value());
  EXPECT_FALSE(s.conical_theta_at(std::nan("")).has_value());
  // A schedule without conical phases has none anywhere.
  const ThetaSchedule plain(std::vector<SchedulePoint>{{50.0, -2.0}, {150.0, -1.0}});
  EXPECT_FALSE(plain.has_conical());
  EXPECT_TRUE(plain.theta_at(100.0).has_value());
  EXPECT_FALSE(plain.conical_theta_at(100.0).has_value());
}

TEST(SupervisorThetaSchedule, RejectsTablesThatCannotBeInterpolated) {
  using V = std::vector<SchedulePoint>;
  EXPECT_EQ(schedule_problem(V{}), "");
  EXPECT_NE(schedule_problem(V{{100.0, 0.0}}), "");
  EXPECT_NE(schedule_problem(V{{100.0, 0.0}, {100.0, 0.1}}).find("ascending"), std::string::npos);
  EXPECT_NE(schedule_problem(V{{100.0, 0.0}, {50.0, 0.1}}).find("ascending"), std::string::npos);
  EXPECT_NE(schedule_problem(V{{50.0, 3.0}, {100.0, -3.0}}).find("unwrapped"), std::string::npos);
  EXPECT_NE(schedule_problem(V{{50.0, std::nan("")}, {100.0, 0.0}}).find("finite"),
            std::string::npos);
  EXPECT_NE(schedule_problem(V(ThetaSchedule::kMaxPoints + 1)), "");
  EXPECT_NE(schedule_problem(V{{50.0, 0.0, true, 0.0}, {100.0, 0.0}}).find("every point"),
            std::string::npos);
  EXPECT_NE(schedule_problem(V{{50.0, 0.0, true, 3.0}, {100.0, 0.0, true, -3.0}})
                .find("conical theta jumps"),
            std::string::npos);
  EXPECT_NE(
      schedule_problem(V{{50.0, 0.0, true, std::nan("")}, {100.0, 0.0, true, 0.0}}).find("finite"),
      std::string::npos);
  EXPECT_THROW(ThetaSchedule(V{{1.0, 0.0}}), std::invalid_argument);
}

TEST(SupervisorConfigValidation, DefaultsAreValidAndEachRuleBites) {
  EXPECT_EQ(config_problem(SupervisorConfig{}), "");
  auto problem = [](auto change) {
    SupervisorConfig c;
    change(c);
    return config_problem(c);
  };
  EXPECT_NE(problem([](SupervisorConfig& c) { c.axes = 0; }), "");
  EXPECT_NE(problem([](SupervisorConfig& c) { c.axes = 5; }), "");
  EXPECT_NE(problem([](SupervisorConfig& c) { c.min_clearance_m = 0.0; }), "");
  EXPECT_NE(problem([](SupervisorConfig& c) {
              c.zones = {0.4, 0.3, 0.5};
            }).find("zones"),
            std::string::npos);
  EXPECT_NE(problem([](SupervisorConfig& c) { c.zones.cd = 1.2; }), "");
  EXPECT_NE(problem([](SupervisorConfig& c) { c.zone_d_dwell_s = -1.0; }), "");
  EXPECT_NE(problem([](SupervisorConfig& c) { c.bad_sample_dwell_s = std::nan(""); }), "");
  EXPECT_NE(problem([](SupervisorConfig& c) { c.overrun_streak_limit = 0; }), "");
  EXPECT_NE(problem([](SupervisorConfig& c) { c.levitation.timeout_s = 0.01; }).find("timeout"),
            std::string::npos);
  EXPECT_NE(problem([](SupervisorConfig& c) { c.levitation.touchdown_max_fraction = 0.9; }), "");
  EXPECT_NE(problem([](SupervisorConfig& c) { c.levitation.centred_fraction = 0.6; }), "");
  EXPECT_NE(problem([](SupervisorConfig& c) { c.compensation.fade_s = 0.02; }).find("20 ms"),
            std::string::npos);
  EXPECT_NE(problem([](SupervisorConfig& c) { c.compensation.parts = {false, true, true}; }), "");
  EXPECT_NE(problem([](SupervisorConfig& c) {
              c.compensation.theta_schedule = {{100.0, 0.0}};
            }).find("theta_schedule"),
            std::string::npos);
  EXPECT_NE(problem([](SupervisorConfig& c) { c.speed.max_accel_hz_per_s = 0.0; }), "");
}

TEST(SupervisorEventText, SaysWhatHappenedInOneLine) {
  const Event trip{.t_s = 1.5,
                   .type = EventType::kTransition,
                   .reason = Reason::kZoneD,
                   .from = State::kCompensating,
                   .to = State::kLanding,
                   .command = Reason::kNone,
                   .value = 0.52};
  EXPECT_EQ(to_string(trip), "t=1.500000 s transition compensating -> landing: zone_d (0.52)");
  const Event refused{.t_s = 2.0,
                      .type = EventType::kCommandRefused,
                      .reason = Reason::kSpeedOutOfSchedule,
                      .from = State::kLevitated,
                      .to = State::kLevitated,
                      .command = Reason::kEnableCompensationCommand,
                      .value = 0.0};
  EXPECT_EQ(to_string(refused),
            "t=2.000000 s command_refused in levitated: enable_compensation refused: "
            "speed_out_of_schedule");
  EXPECT_EQ(to_string(CommandReply{3, CommandType::kReset, false, Reason::kWrongState}),
            "command 3 reset: refused (wrong_state)");
}

TEST(SupervisorOperatorCommand, NamesRoundTrip) {
  for (CommandType t :
       {CommandType::kLevitate, CommandType::kLand, CommandType::kEnableCompensation,
        CommandType::kDisableCompensation, CommandType::kSetSpeed, CommandType::kReset}) {
    ASSERT_EQ(parse_command_type(to_string(t)), t);
  }
  EXPECT_EQ(to_string(CommandType::kEnableCompensation), "enable_compensation");
  EXPECT_FALSE(parse_command_type("fly").has_value());
}

TEST(SupervisorEventList, DropsAndCountsBeyondItsCapacity) {
  EventList l;
  for (std::size_t i = 0; i < EventList::kCapacity + 3; ++i) l.push(Event{});
  EXPECT_EQ(l.size(), EventList::kCapacity);
  EXPECT_EQ(l.dropped(), 3u);
}

}  // namespace
}  // namespace ambd::supervisor
