// Issue 5's rule: without real-time scheduling a real rig (Rig::requires_realtime()) refuses to
// levitate unless the config says rt.allow_non_realtime; the sim rig levitates anyway. The rig
// here is the sim rig's plant behind a test double that says it is hardware (any backend named
// other than "sim"), so the RT loop cannot tell it from hardware.
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "daemon/config/daemon_config.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/rig/sim_rig.hpp"
#include "daemon/rt/realtime_policy.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "supervisor/supervisor.hpp"
#include "tests/repo_path.hpp"

namespace ambd::daemon {
namespace {

using supervisor::OperatorCommand;
using supervisor::Reason;
using supervisor::State;

static_assert(levitation_permitted(false, false, false));
static_assert(levitation_permitted(true, true, false));
static_assert(levitation_permitted(true, false, true));
static_assert(!levitation_permitted(true, false, false));

const std::string kConfig = ambd::test::repo_path("config/ambd.json");

// The sim rig under another backend's name.
class HardwareLikeRig final : public Rig {
 public:
  HardwareLikeRig(SimRig& sim, const char* backend) : sim_(sim), backend_(backend) {}
  [[nodiscard]] std::size_t axes() const noexcept override { return sim_.axes(); }
  RigStatus read(RigSample& sample) noexcept override { return sim_.read(sample); }
  RigStatus write(const RigCommand& command) noexcept override { return sim_.write(command); }
  [[nodiscard]] RigHealth health() const noexcept override { return sim_.health(); }
  [[nodiscard]] const char* backend() const noexcept override { return backend_; }
  [[nodiscard]] double time_s() const noexcept override { return sim_.time_s(); }
  [[nodiscard]] bool requires_realtime() const noexcept override {
    return std::string_view(backend_) != "sim" || sim_.requires_realtime();
  }

 private:
  SimRig& sim_;
  const char* backend_;
};

struct Loop {
  DaemonConfig config = load_daemon_config(kConfig);
  SimRig sim{std::move(config.plant), 1.0 / config.loop.rate_hz};
  HardwareLikeRig rig;
  supervisor::Supervisor supervisor{config.supervisor};
  std::unique_ptr<CommandQueue> commands = std::make_unique<CommandQueue>();
  std::unique_ptr<EventQueue> events = std::make_unique<EventQueue>();
  std::unique_ptr<TelemetryRing> telemetry = std::make_unique<TelemetryRing>();
  std::unique_ptr<StatusBox> status = std::make_unique<StatusBox>();
  std::optional<RtLoop> loop;

  Loop(const char* backend, bool allow_non_realtime) : rig(sim, backend) {
    config.loop.allow_non_realtime = allow_non_realtime;
    loop.emplace(rig, *config.controller, supervisor, config.loop,
                 LoopChannels{*commands, *events, *telemetry, *status});
  }
  // Periods called directly: no RT set-up ran, so the loop counts as not real time.
  void run_for(double seconds) {
    const double Ts = loop->period_s();
    for (long k = 0; k < std::lround(seconds / Ts); ++k) {
      loop->period(static_cast<double>(k) * Ts);
      TelemetryRecord r;
      while (telemetry->try_pop(r)) {
      }
    }
  }
  std::optional<supervisor::CommandReply> reply_to(std::uint32_t id) {
    std::optional<supervisor::CommandReply> found;
    LoopEvent e;
    while (events->try_pop(e)) {
      if (e.kind == LoopEvent::Kind::kReply && e.reply.id == id) found = e.reply;
    }
    return found;
  }
};

// The reply to a levitate sent into a fresh loop on that backend, after seconds of periods.
supervisor::CommandReply levitate(Loop& l, double seconds) {
  EXPECT_TRUE(l.commands->try_push(OperatorCommand::levitate(5)));
  l.run_for(seconds);
  const auto reply = l.reply_to(5);
  EXPECT_TRUE(reply.has_value());
  return reply.value_or(supervisor::CommandReply{});
}

TEST(RealtimeRefusal, HardwareRigWithoutRealtimeRefusesToLevitate) {
  Loop l("can", false);
  const supervisor::CommandReply reply = levitate(l, 0.5);
  EXPECT_FALSE(reply.accepted);
  EXPECT_EQ(reply.reason, Reason::kNotRealtime);
  EXPECT_EQ(supervisor::to_string(Reason::kNotRealtime), "not_realtime");
  // The supervisor never saw it: still idle, coils never on.
  EXPECT_EQ(l.loop->last_decision().state, State::kIdle);
  EXPECT_FALSE(l.loop->last_command().coils_on);
  // Other commands still reach the supervisor (land from idle: its own refusal).
  ASSERT_TRUE(l.commands->try_push(OperatorCommand::land(6)));
  l.run_for(0.01);
  const auto land = l.reply_to(6);
  ASSERT_TRUE(land.has_value());
  EXPECT_EQ(land->reason, Reason::kWrongState);
}

TEST(RealtimeRefusal, ExplicitAllowLetsHardwareRigLevitateWithoutRealtime) {
  Loop l("can", true);
  EXPECT_TRUE(levitate(l, 1.0).accepted);
  EXPECT_EQ(l.loop->last_decision().state, State::kLevitated);
}

TEST(RealtimeRefusal, SimRigLevitatesWithoutRealtime) {
  Loop l("sim", false);
  EXPECT_TRUE(levitate(l, 1.0).accepted);
  EXPECT_EQ(l.loop->last_decision().state, State::kLevitated);
}

// What the threaded loop answered, as the child process saw it.
struct ThreadedAnswer {
  bool replied = false;
  bool accepted = false;
  bool realtime = false;
  Reason reason = Reason::kNone;
  bool memory_locked_in_parent = false;  // the parent's own VmLck after the child ran
};

// The thread body's RT set-up calls mlockall(MCL_CURRENT | MCL_FUTURE), which would lock every
// later test's memory in this process (and SCHED_FIFO its thread): it runs in a forked child,
// which hands its answer back through a pipe.
ThreadedAnswer threaded_levitate_in_child() {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    ThreadedAnswer a;
    Loop l("can", false);
    std::atomic<bool> stop{false};
    std::thread rt([&] { l.loop->run(stop); });
    (void)l.commands->try_push(OperatorCommand::levitate(9));
    std::optional<supervisor::CommandReply> reply;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!reply && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      reply = l.reply_to(9);
      TelemetryRecord r;
      while (l.telemetry->try_pop(r)) {
      }
    }
    stop = true;
    rt.join();
    LoopStatus s;
    if (l.status->try_read(s)) a.realtime = s.realtime;
    if (reply) {
      a.replied = true;
      a.accepted = reply->accepted;
      a.reason = reply->reason;
    }
    const ssize_t n = write(fds[1], &a, sizeof a);
    _exit(n == static_cast<ssize_t>(sizeof a) ? 0 : 1);
  }
  close(fds[1]);
  ThreadedAnswer a;
  const ssize_t n = read(fds[0], &a, sizeof a);
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  if (n != static_cast<ssize_t>(sizeof a) || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return {};
  }
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmLck:", 0) == 0) a.memory_locked_in_parent = std::atol(line.c_str() + 6) > 0;
  }
  return a;
}

// Through the thread body: RT set-up decides. Whether this machine grants SCHED_FIFO or not,
// the hardware rig's levitate is accepted exactly when it did.
TEST(RealtimeRefusal, ThreadedLoopDecidesOnWhatTheSetupGranted) {
  const ThreadedAnswer a = threaded_levitate_in_child();
  ASSERT_TRUE(a.replied);
  EXPECT_EQ(a.accepted, a.realtime);
  if (!a.realtime) {
    EXPECT_EQ(a.reason, Reason::kNotRealtime);
  }
  EXPECT_FALSE(a.memory_locked_in_parent);  // the test process itself was left alone
}

TEST(RealtimeRefusal, ConfigKeyDefaultsToFalse) {
  EXPECT_FALSE(load_daemon_config(kConfig).loop.allow_non_realtime);
  nlohmann::json j = ambd::test::read_shipped_json("config/ambd.json");
  j["rt"]["allow_non_realtime"] = true;
  const auto path = std::filesystem::temp_directory_path() /
                    ("ambd_allow_non_realtime_" + std::to_string(getpid()) + ".json");
  std::ofstream(path) << j.dump(2);
  EXPECT_TRUE(load_daemon_config(path.string()).loop.allow_non_realtime);
  j["rt"]["allow_non_realtime"] = "yes";
  std::ofstream(path) << j.dump(2);
  EXPECT_THROW((void)load_daemon_config(path.string()), ambd::config::ConfigError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ambd::daemon
