// The RT loop's period, called directly (no thread, no sleeping): it levitates the sim rig
// from the touchdown ring under the supervisor, lands it on command, never lets a non-finite
// or out-of-limit current reach the rig, and does not allocate in 1e5 periods.
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/rig/fault_injector.hpp"
#include "daemon/rig/sim_rig.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "supervisor/supervisor.hpp"
#include "tests/repo_path.hpp"

namespace ambd::daemon {
namespace {

using supervisor::ControllerMode;
using supervisor::OperatorCommand;
using supervisor::State;

// Everything the loop borrows, built from the daemon's default config.
struct Bench {
  DaemonConfig config = load_daemon_config(ambd::test::repo_path("config/ambd.json"));
  SimRig rig{std::move(config.plant), 1.0 / config.loop.rate_hz};
  supervisor::Supervisor supervisor{config.supervisor};
  std::unique_ptr<CommandQueue> commands = std::make_unique<CommandQueue>();
  std::unique_ptr<EventQueue> events = std::make_unique<EventQueue>();
  std::unique_ptr<TelemetryRing> telemetry = std::make_unique<TelemetryRing>();
  std::unique_ptr<StatusBox> status = std::make_unique<StatusBox>();
  RtLoop loop{rig, *config.controller, supervisor, config.loop,
              LoopChannels{*commands, *events, *telemetry, *status}};
  long k = 0;

  double Ts() const { return loop.period_s(); }
  void run_for(double seconds) {
    const long n = std::lround(seconds / Ts());
    for (long i = 0; i < n; ++i, ++k) loop.period(static_cast<double>(k) * Ts());
  }
  void drain() {
    LoopEvent e;
    while (events->try_pop(e)) {
    }
    TelemetryRecord r;
    while (telemetry->try_pop(r)) {
    }
  }
};

TEST(RtLoop, LevitatesFromTouchdownAndLandsOnCommand) {
  Bench b;
  b.run_for(0.01);
  EXPECT_EQ(b.loop.last_decision().state, State::kIdle);
  EXPECT_FALSE(b.loop.last_command().coils_on);
  const double clearance_m = b.config.supervisor.min_clearance_m;
  EXPECT_GT(std::abs(b.loop.last_sample().measurement.displacement_m[1]), 0.9 * clearance_m);

  ASSERT_TRUE(b.commands->try_push(OperatorCommand::levitate(7)));
  b.run_for(1.0);
  EXPECT_EQ(b.loop.last_decision().state, State::kLevitated);
  EXPECT_EQ(b.loop.last_decision().mode, ControllerMode::kPid);
  // Levitated means centred: inside zone A and converged near the centre.
  const auto m = b.loop.last_sample().measurement;
  EXPECT_LT(std::hypot(m.displacement_m[0], m.displacement_m[1]), 0.1 * clearance_m);

  // The reply to the levitate command came back through the event queue.
  bool replied = false;
  LoopEvent e;
  while (b.events->try_pop(e)) {
    if (e.kind == LoopEvent::Kind::kReply && e.reply.id == 7) replied = e.reply.accepted;
  }
  EXPECT_TRUE(replied);

  ASSERT_TRUE(b.commands->try_push(OperatorCommand::land()));
  b.run_for(1.0);
  EXPECT_EQ(b.loop.last_decision().state, State::kIdle);
  EXPECT_FALSE(b.loop.last_command().coils_on);
  for (double i : b.loop.last_command().current_ref_A) EXPECT_EQ(i, 0.0);

  // The status snapshot tells a non-RT reader the same.
  LoopStatus s;
  ASSERT_TRUE(b.status->try_read(s));
  EXPECT_EQ(s.state, State::kIdle);
  EXPECT_EQ(s.commands_taken, 2u);
  EXPECT_EQ(s.bad_samples, 0u);
  EXPECT_EQ(s.non_finite_commands, 0u);
}

TEST(RtLoop, HundredThousandPeriodsDoNotAllocate) {
  Bench b;
  b.run_for(0.001);
  // Lift, hold, land, lift again: every state the default config reaches, inside the count.
  const ambd::test::AllocationCounter counter;
  for (int round = 0; round < 4; ++round) {
    (void)b.commands->try_push(OperatorCommand::levitate());
    b.run_for(1.5);
    (void)b.commands->try_push(OperatorCommand::land());
    b.run_for(1.0);
    b.drain();  // the consumers' side; popping does not allocate either
  }
  const std::size_t allocations = counter.allocations();
  EXPECT_GE(b.k, 100000);
  EXPECT_EQ(allocations, 0u);
}

// A controller that commands whatever the test sets: NaN, infinity, huge steps.
class ScriptedController final : public control::Controller {
 public:
  explicit ScriptedController(std::size_t axes) : axes_(axes) {}
  std::size_t axes() const noexcept override { return axes_; }
  void step(const control::Measurement&, const control::AxisArray&,
            control::AxisArray& out) noexcept override {
    out = next;
  }
  void reset() noexcept override {}
  control::AxisArray next{};

 private:
  std::size_t axes_;
};

// A rig that records what it was sent and delivers a fixed centred sample.
class RecordingRig final : public Rig {
 public:
  std::size_t axes() const noexcept override { return 2; }
  RigStatus read(RigSample& s) noexcept override {
    s.seq = ++seq;
    s.measurement = {};
    return RigStatus::kOk;
  }
  RigStatus write(const RigCommand& c) noexcept override {
    last = c;
    for (double i : c.current_ref_A) all_finite = all_finite && std::isfinite(i);
    return RigStatus::kOk;
  }
  RigHealth health() const noexcept override { return {}; }
  const char* backend() const noexcept override { return "recording"; }
  std::uint64_t seq = 0;
  RigCommand last{};
  bool all_finite = true;
};

TEST(RtLoop, LimiterClampsSlewsAndStopsNonFiniteCurrents) {
  RecordingRig rig;
  ScriptedController controller(2);
  supervisor::SupervisorConfig sc;
  sc.axes = 2;
  supervisor::Supervisor sup(sc);
  LoopConfig lc;
  lc.rate_hz = 10000.0;
  lc.limiter.current_limit_A = 2.0;
  lc.limiter.slew_A_per_s = 1000.0;  // 0.1 A per period
  // Not the sim rig, and no RT set-up (period() called directly): levitate needs the opt-in.
  lc.allow_non_realtime = true;
  auto commands = std::make_unique<CommandQueue>();
  auto events = std::make_unique<EventQueue>();
  auto telemetry = std::make_unique<TelemetryRing>();
  auto status = std::make_unique<StatusBox>();
  RtLoop loop(rig, controller, sup, lc, {*commands, *events, *telemetry, *status});
  double t = 0.0;
  auto step = [&] {
    loop.period(t);
    t += 1e-4;
  };
  // The rotor reads centred; levitate (the supervisor turns the coils on).
  step();
  ASSERT_TRUE(commands->try_push(OperatorCommand::levitate()));
  controller.next = {10.0, -10.0, 0.0, 0.0};
  step();
  ASSERT_TRUE(loop.last_command().coils_on);
  // One period: a 0.1 A slew step, not 10 A.
  EXPECT_NEAR(loop.last_command().current_ref_A[0], 0.1, 1e-12);
  EXPECT_NEAR(loop.last_command().current_ref_A[1], -0.1, 1e-12);
  for (int i = 0; i < 50; ++i) step();
  // Then held at the current limit.
  EXPECT_DOUBLE_EQ(loop.last_command().current_ref_A[0], 2.0);
  EXPECT_DOUBLE_EQ(loop.last_command().current_ref_A[1], -2.0);

  controller.next = {std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity(), 0.0, 0.0};
  for (int i = 0; i < 30; ++i) step();
  EXPECT_TRUE(rig.all_finite);
  // Anything non-finite (NaN, +inf) -> 0, reached through the slew limit: from +-2 A at
  // 0.1 A per period, there after 20 periods. Never non-finite on the way.
  EXPECT_NEAR(loop.last_command().current_ref_A[0], 0.0, 1e-9);
  EXPECT_NEAR(loop.last_command().current_ref_A[1], 0.0, 1e-9);
  loop.publish_status();
  LoopStatus s;
  ASSERT_TRUE(status->try_read(s));
  EXPECT_EQ(s.non_finite_commands, 30u);
}

TEST(RtLoop, AFailedXSensorSwitchesOffTheXCoilsAndLandsOnY) {
  Bench b;
  ASSERT_TRUE(b.commands->try_push(OperatorCommand::levitate()));
  b.run_for(1.0);
  ASSERT_EQ(b.loop.last_decision().state, State::kLevitated);
  b.drain();
  FaultSpec nan_x;
  nan_x.t_s = b.rig.plant().time_s();
  nan_x.kind = FaultKind::kGarbage;  // NaN on x from now on
  FaultInjector injector({nan_x}, 2, 1);
  b.rig.set_fault_injector(&injector);

  const ::ambd::test::AllocationCounter counter;
  bool degraded = false;
  const long n = std::lround(0.6 / b.Ts());
  for (long i = 0; i < n; ++i, ++b.k) {
    b.loop.period(static_cast<double>(b.k) * b.Ts());
    const RigCommand& c = b.loop.last_command();
    for (double a : c.current_ref_A) ASSERT_TRUE(std::isfinite(a));
    if (b.loop.last_decision().state == State::kDegradedLanding) {
      degraded = true;
      // The x amplifier disabled with zero current, y under control.
      EXPECT_TRUE(c.coils_on);
      EXPECT_FALSE(c.axis_coils_on[0]);
      EXPECT_TRUE(c.axis_coils_on[1]);
      EXPECT_EQ(c.current_ref_A[0], 0.0);
      EXPECT_EQ(b.rig.applied_A()[0], 0.0);
    }
    if (i % 1000 == 0) b.drain();
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(degraded);
  EXPECT_EQ(b.loop.last_decision().state, State::kFaulted);  // landed: land ramp 0.3 s
  EXPECT_TRUE(b.loop.last_decision().failed_axes[0]);
  EXPECT_EQ(b.loop.counters().non_finite_commands, 0u);
  b.rig.set_fault_injector(nullptr);
}

TEST(RtLoop, RepeatedSampleCountsAsBad) {
  // A rig whose sequence number does not advance delivers stale samples.
  class FrozenRig final : public Rig {
   public:
    std::size_t axes() const noexcept override { return 2; }
    RigStatus read(RigSample& s) noexcept override {
      s.seq = 5;
      s.measurement = {};
      return RigStatus::kOk;
    }
    RigStatus write(const RigCommand&) noexcept override { return RigStatus::kOk; }
    RigHealth health() const noexcept override { return {}; }
    const char* backend() const noexcept override { return "frozen"; }
  } rig;
  ScriptedController controller(2);
  supervisor::SupervisorConfig sc;
  sc.axes = 2;
  supervisor::Supervisor sup(sc);
  auto commands = std::make_unique<CommandQueue>();
  auto events = std::make_unique<EventQueue>();
  auto telemetry = std::make_unique<TelemetryRing>();
  auto status = std::make_unique<StatusBox>();
  RtLoop loop(rig, controller, sup, LoopConfig{}, {*commands, *events, *telemetry, *status});
  for (int k = 0; k < 100; ++k) loop.period(k * 1e-4);
  loop.publish_status();
  LoopStatus s;
  ASSERT_TRUE(status->try_read(s));
  EXPECT_EQ(s.bad_samples, 99u);  // all but the first
}

}  // namespace
}  // namespace ambd::daemon
