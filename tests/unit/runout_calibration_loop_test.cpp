// The runout calibration as the daemon runs it: an operator's calibrate_runout through the RT
// loop's command queue (the loop's own command, rt_loop.hpp). Accepted only while levitated at
// a slow roll for at least two revolutions; while it runs the speed and the compensation are
// held; it ends with the table in the loop's RunoutBox and a kRunoutCalibrated event once the
// estimate has settled (else kRunoutCalibrationUnsettled, nothing taken), or is dropped when
// the supervisor leaves levitated. The sim rig's plant (config/plants/paper_a.json)
// has 0.20 um of 1x runout at 0 deg on x and -90 deg on y: the table must find it.
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control/controllers/compensation_control.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/rig/sim_rig.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "supervisor/supervisor.hpp"
#include "tests/repo_path.hpp"

namespace ambd::daemon {
namespace {

using supervisor::OperatorCommand;
using supervisor::Reason;
using supervisor::State;

constexpr double kPi = 3.141592653589793;

struct Bench {
  explicit Bench(const std::string& config_file = "config/ambd_compound.json")
      : config(load_daemon_config(ambd::test::repo_path(config_file))),
        rig(std::move(config.plant), 1.0 / config.loop.rate_hz),
        supervisor(config.supervisor),
        loop(rig, *config.controller, supervisor, config.loop,
             LoopChannels{*commands, *events, *telemetry, *status, runout.get()}) {}

  DaemonConfig config;
  SimRig rig;
  supervisor::Supervisor supervisor;
  std::unique_ptr<CommandQueue> commands = std::make_unique<CommandQueue>();
  std::unique_ptr<EventQueue> events = std::make_unique<EventQueue>();
  std::unique_ptr<TelemetryRing> telemetry = std::make_unique<TelemetryRing>();
  std::unique_ptr<StatusBox> status = std::make_unique<StatusBox>();
  std::unique_ptr<RunoutBox> runout = std::make_unique<RunoutBox>();
  RtLoop loop;
  long k = 0;
  std::uint32_t next_id = 100;

  void run_for(double seconds) {
    const double Ts = loop.period_s();
    const long n = std::lround(seconds / Ts);
    for (long i = 0; i < n; ++i, ++k) {
      loop.period(static_cast<double>(k) * Ts);
      TelemetryRecord r;
      while (telemetry->try_pop(r)) {
      }
    }
  }
  // Sends a command, runs one period, returns the reply (a refusal or an acceptance).
  supervisor::CommandReply send(OperatorCommand c) {
    c.id = next_id++;
    EXPECT_TRUE(commands->try_push(c));
    run_for(loop.period_s());
    std::optional<supervisor::CommandReply> reply;
    LoopEvent e;
    while (events->try_pop(e)) {
      if (e.kind == LoopEvent::Kind::kReply && e.reply.id == c.id) reply = e.reply;
      if (e.kind == LoopEvent::Kind::kRunoutCalibrated) calibrated_events++;
      if (e.kind == LoopEvent::Kind::kRunoutCalibrationAborted) aborted_events++;
      if (e.kind == LoopEvent::Kind::kRunoutCalibrationUnsettled) unsettled.push_back(e.value);
    }
    EXPECT_TRUE(reply.has_value()) << "no reply to " << supervisor::to_string(c.type);
    return reply.value_or(supervisor::CommandReply{});
  }
  void drain_events() {
    LoopEvent e;
    while (events->try_pop(e)) {
      if (e.kind == LoopEvent::Kind::kRunoutCalibrated) calibrated_events++;
      if (e.kind == LoopEvent::Kind::kRunoutCalibrationAborted) aborted_events++;
      if (e.kind == LoopEvent::Kind::kRunoutCalibrationUnsettled) unsettled.push_back(e.value);
      if (e.kind == LoopEvent::Kind::kRunoutCalibrated) settled_change = e.value;
    }
  }
  void levitate_at(double speed_hz) {
    ASSERT_TRUE(send(OperatorCommand::levitate()).accepted);
    run_for(1.2);
    ASSERT_EQ(loop.last_decision().state, State::kLevitated);
    if (speed_hz > 0.0) {
      ASSERT_TRUE(send(OperatorCommand::set_speed(speed_hz)).accepted);
      run_for(0.5);
    }
    drain_events();
  }
  control::CompensationControl& compensation() {
    return dynamic_cast<control::CompensationControl&>(*config.controller);
  }
  int calibrated_events = 0;
  int aborted_events = 0;
  std::vector<double> unsettled;  // their revolution_change
  double settled_change = -1.0;
};

TEST(RunoutCalibrationLoop, RefusedOutsideASlowRollWhileLevitated) {
  Bench b;
  EXPECT_EQ(b.send(OperatorCommand::calibrate_runout(2.0)).reason, Reason::kWrongState);  // idle
  b.levitate_at(0.0);
  EXPECT_EQ(b.send(OperatorCommand::calibrate_runout(2.0)).reason, Reason::kSpeedOutOfRange);
  ASSERT_TRUE(b.send(OperatorCommand::set_speed(2.0)).accepted);
  b.run_for(0.5);
  // 1 s at 2 Hz is two revolutions: the settle check compares the last two after the first.
  EXPECT_EQ(b.send(OperatorCommand::calibrate_runout(1.0)).reason, Reason::kInvalidDuration);
  EXPECT_EQ(b.send(OperatorCommand::calibrate_runout(std::nan(""))).reason,
            Reason::kInvalidDuration);
  ASSERT_TRUE(b.send(OperatorCommand::set_speed(40.0)).accepted);
  b.run_for(2.0);
  EXPECT_EQ(b.send(OperatorCommand::calibrate_runout(2.0)).reason, Reason::kSpeedOutOfRange);
  EXPECT_FALSE(b.compensation().compensation_status().calibrating);
  EXPECT_EQ(b.calibrated_events, 0);
}

TEST(RunoutCalibrationLoop, APlainPidHasNoCalibration) {
  Bench b("config/ambd.json");
  b.levitate_at(0.0);
  EXPECT_EQ(b.send(OperatorCommand::calibrate_runout(2.0)).reason, Reason::kNoRunoutCalibration);
}

TEST(RunoutCalibrationLoop, MeasuresThePlantsRunoutAndHoldsSpeedAndCompensationMeanwhile) {
  Bench b;
  b.levitate_at(2.0);
  EXPECT_FALSE(b.compensation().runout_table().valid());
  const supervisor::CommandReply accepted = b.send(OperatorCommand::calibrate_runout(3.0));
  EXPECT_TRUE(accepted.accepted) << supervisor::to_string(accepted.reason);
  EXPECT_EQ(accepted.type, supervisor::CommandType::kCalibrateRunout);
  EXPECT_TRUE(b.compensation().compensation_status().calibrating);
  EXPECT_EQ(b.send(OperatorCommand::calibrate_runout(1.5)).reason, Reason::kCalibrating);
  EXPECT_EQ(b.send(OperatorCommand::set_speed(50.0)).reason, Reason::kCalibrating);
  EXPECT_EQ(b.send(OperatorCommand::enable_compensation()).reason, Reason::kCalibrating);
  b.run_for(0.2);
  LoopStatus s;
  b.loop.publish_status();
  ASSERT_TRUE(b.status->try_read(s));
  EXPECT_TRUE(s.runout_calibrating);
  EXPECT_FALSE(s.runout_valid);

  b.run_for(2.9);
  b.drain_events();
  EXPECT_EQ(b.calibrated_events, 1);
  EXPECT_FALSE(b.compensation().compensation_status().calibrating);
  control::RunoutTable table;
  ASSERT_TRUE(b.runout->try_read(table));
  ASSERT_TRUE(table.valid());
  ASSERT_EQ(table.order_count(), 1u);
  EXPECT_NEAR(table.amplitude_m(0, 0), 0.20e-6, 0.02e-6);
  EXPECT_NEAR(table.amplitude_m(1, 0), 0.20e-6, 0.02e-6);
  EXPECT_NEAR(table.sine_phase_rad(0, 0) * 180.0 / kPi, 0.0, 5.0);
  EXPECT_NEAR(table.sine_phase_rad(1, 0) * 180.0 / kPi, -90.0, 5.0);
  EXPECT_GE(b.settled_change, 0.0);
  EXPECT_LE(b.settled_change, 0.1);  // the default settle_tolerance
  b.loop.publish_status();
  ASSERT_TRUE(b.status->try_read(s));
  EXPECT_FALSE(s.runout_calibrating);
  EXPECT_TRUE(s.runout_valid);
  // Done: the speed and the compensation are the operator's again.
  EXPECT_TRUE(b.send(OperatorCommand::set_speed(3.0)).accepted);
}

// 1.6 s at 2 Hz is three revolutions, too few for paper A's loop to settle: nothing is taken,
// and the loop says by how much it missed.
TEST(RunoutCalibrationLoop, AnUnsettledCalibrationLeavesTheTableAsItWas) {
  Bench b;
  b.levitate_at(2.0);
  ASSERT_TRUE(b.send(OperatorCommand::calibrate_runout(1.6)).accepted);
  b.run_for(1.7);
  b.drain_events();
  EXPECT_EQ(b.calibrated_events, 0);
  ASSERT_EQ(b.unsettled.size(), 1u);
  EXPECT_GT(b.unsettled[0], 0.1);
  EXPECT_LT(b.unsettled[0], 1.0);
  EXPECT_FALSE(b.compensation().runout_table().valid());
  EXPECT_FALSE(b.compensation().compensation_status().calibrating);
  control::RunoutTable table;
  EXPECT_FALSE(b.runout->try_read(table));
}

TEST(RunoutCalibrationLoop, ALandingDropsTheCalibrationAndKeepsTheTableInUse) {
  Bench b;
  b.levitate_at(2.0);
  ASSERT_TRUE(b.send(OperatorCommand::calibrate_runout(3.0)).accepted);
  b.run_for(0.5);
  ASSERT_TRUE(b.send(OperatorCommand::land()).accepted);
  EXPECT_EQ(b.aborted_events, 1);
  EXPECT_FALSE(b.compensation().compensation_status().calibrating);
  EXPECT_FALSE(b.compensation().runout_table().valid());
  b.run_for(3.0);
  b.drain_events();
  EXPECT_EQ(b.calibrated_events, 0);
  control::RunoutTable table;
  EXPECT_FALSE(b.runout->try_read(table));
}

TEST(RunoutCalibrationLoop, ACalibrationDoesNotAllocate) {
  Bench b;
  b.levitate_at(2.0);
  const ambd::test::AllocationCounter counter;
  (void)b.commands->try_push(OperatorCommand::calibrate_runout(3.0));
  b.run_for(3.1);
  const std::size_t allocations = counter.allocations();
  b.drain_events();
  EXPECT_EQ(b.calibrated_events, 1);
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace ambd::daemon
