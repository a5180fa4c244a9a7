// What the RT loop does with a rig that fails: a rig that has shut itself off
// (RigStatus::kDeactivate) faults the supervisor at once, coils off, with its own reason; a rig
// that fails every period does not fill the event queue with notices, so the transition that
// follows still reaches the non-RT side.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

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

// The sim rig, with the status of each read and write set by the test.
class StatusRig final : public Rig {
 public:
  explicit StatusRig(Rig& inner) : inner_(inner) {}
  std::size_t axes() const noexcept override { return inner_.axes(); }
  RigStatus read(RigSample& s) noexcept override {
    const RigStatus inner = inner_.read(s);
    return read_status == RigStatus::kOk ? inner : read_status;
  }
  RigStatus write(const RigCommand& c) noexcept override {
    last = c;
    const RigStatus inner = inner_.write(c);
    return write_status == RigStatus::kOk ? inner : write_status;
  }
  RigHealth health() const noexcept override { return inner_.health(); }
  const char* backend() const noexcept override { return inner_.backend(); }
  double time_s() const noexcept override { return inner_.time_s(); }
  bool requires_realtime() const noexcept override { return inner_.requires_realtime(); }

  RigStatus read_status = RigStatus::kOk;
  RigStatus write_status = RigStatus::kOk;
  RigCommand last{};

 private:
  Rig& inner_;
};

struct Bench {
  DaemonConfig config = load_daemon_config(ambd::test::repo_path("config/ambd.json"));
  SimRig sim{std::move(config.plant), 1.0 / config.loop.rate_hz};
  StatusRig rig{sim};
  supervisor::Supervisor supervisor{config.supervisor};
  std::unique_ptr<CommandQueue> commands = std::make_unique<CommandQueue>();
  std::unique_ptr<EventQueue> events = std::make_unique<EventQueue>();
  std::unique_ptr<TelemetryRing> telemetry = std::make_unique<TelemetryRing>();
  std::unique_ptr<StatusBox> status = std::make_unique<StatusBox>();
  RtLoop loop{rig, *config.controller, supervisor, config.loop,
              LoopChannels{*commands, *events, *telemetry, *status}};
  long k = 0;

  void run_for(double seconds) {
    const long n = std::lround(seconds / loop.period_s());
    for (long i = 0; i < n; ++i, ++k) loop.period(static_cast<double>(k) * loop.period_s());
  }
  void drain_telemetry() {
    TelemetryRecord r;
    while (telemetry->try_pop(r)) {
    }
  }
  void levitate() {
    ASSERT_TRUE(commands->try_push(OperatorCommand::levitate()));
    run_for(1.0);
    ASSERT_EQ(loop.last_decision().state, State::kLevitated);
  }
};

TEST(RtLoopRigStatus, ADeactivatedRigFaultsAtOnceWithCoilsOff) {
  for (const bool on_read : {true, false}) {
    Bench b;
    b.levitate();
    (on_read ? b.rig.read_status : b.rig.write_status) = RigStatus::kDeactivate;
    b.run_for(0.0002);  // two periods: a write's status is seen by the next period's decision
    b.rig.read_status = RigStatus::kOk;  // it says so once; the loop must remember
    b.rig.write_status = RigStatus::kOk;
    b.run_for(0.0001);
    EXPECT_EQ(b.loop.last_decision().state, State::kFaulted) << (on_read ? "read" : "write");
    EXPECT_EQ(b.loop.last_decision().latched_trip, Reason::kRigDeactivated);
    EXPECT_FALSE(b.rig.last.coils_on);

    // Latched: a reset does not bring it back (the rig will not come back without a restart).
    ASSERT_TRUE(b.commands->try_push(OperatorCommand::reset()));
    b.run_for(0.01);
    EXPECT_EQ(b.loop.last_decision().state, State::kFaulted);
    LoopStatus s;
    ASSERT_TRUE(b.status->try_read(s));
    EXPECT_TRUE(s.rig_deactivated);
  }
}

TEST(RtLoopRigStatus, ARigFailingEveryPeriodLeavesRoomForTheTransition) {
  Bench b;
  b.levitate();
  LoopEvent e;
  while (b.events->try_pop(e)) {
  }
  // Every write fails for 5 s (50000 periods) and nobody drains the event queue: the loop
  // flies on (a write error is not a bad sample), and the notices are coalesced.
  b.rig.write_status = RigStatus::kError;
  for (int i = 0; i < 50; ++i) {
    b.run_for(0.1);
    b.drain_telemetry();
  }
  EXPECT_EQ(b.loop.last_decision().state, State::kLevitated);
  EXPECT_LE(b.events->size(), 6u);  // one per second
  EXPECT_EQ(b.events->dropped(), 0u);

  ASSERT_TRUE(b.commands->try_push(OperatorCommand::land(9)));
  b.run_for(1.0);
  bool landed = false;
  std::uint64_t notice_periods = 0;
  while (b.events->try_pop(e)) {
    if (e.kind == LoopEvent::Kind::kSupervisor && e.event.to == State::kIdle) landed = true;
    if (e.kind == LoopEvent::Kind::kNotice && e.notice == LoopNotice::kRigWriteFailed) {
      notice_periods += e.count;
    }
  }
  EXPECT_TRUE(landed);
  LoopStatus s;
  ASSERT_TRUE(b.status->try_read(s));
  // The counts add up: every failed period is in a queued notice or counted as coalesced
  // since the last one queued.
  EXPECT_EQ(s.rig_errors, 60000u);
  EXPECT_GT(notice_periods, 50000u);
  EXPECT_GT(s.notices_coalesced, 59000u);
}

}  // namespace
}  // namespace ambd::daemon
