// `ambd run` under a service manager's notify socket: the real binary, a real unix datagram
// socket as NOTIFY_SOCKET, WATCHDOG_USEC as systemd sets it. It must say READY=1, STATUS= with
// the state, WATCHDOG=1 while it runs, STOPPING=1 at the end; and when its RT thread (alone) is
// frozen -- stopped with ptrace, no hook in the daemon -- the pings must stop while the main
// thread goes on, and come back when the thread does; when its main thread alone is frozen (a
// disk stall), the pings must go on.
#include <fcntl.h>
#include <signal.h>
#include <sys/ptrace.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cli_run.hpp"
#include "tests/notify_socket.hpp"

namespace {

namespace fs = std::filesystem;
using ambd::test::count_lines;
using ambd::test::Notification;
using ambd::test::NotifyCollector;
using ambd::test::NotifySocket;
using ambd::test::ScopedEnv;

constexpr double kWatchdog_s = 0.2;  // WATCHDOG_USEC: pings every 100 ms

std::size_t pings_after(const std::vector<Notification>& all, double t_s) {
  std::size_t n = 0;
  for (const Notification& m : all) n += m.t_s > t_s && m.text == "WATCHDOG=1" ? 1 : 0;
  return n;
}

// The service manager's side: the socket, read on its own thread, and the environment systemd
// gives a Type=notify service with WatchdogSec= (children started now inherit it).
struct Manager {
  NotifySocket socket;
  NotifyCollector collector{socket};
  ScopedEnv notify{"NOTIFY_SOCKET", socket.path()};
  ScopedEnv watchdog{"WATCHDOG_USEC", std::to_string(static_cast<long>(kWatchdog_s * 1e6))};
};

TEST(SystemdNotifyCli, RunSendsReadyStatusWatchdogAndStopping) {
  Manager m;
  ASSERT_TRUE(m.socket.ok()) << m.socket.path();
  NotifyCollector& collector = m.collector;

  const ambd::test::CliRun r = ambd::test::run_ambd(
      "run --config " + ambd::test::repo_path("config/ambd.json") + " --levitate --duration-s 1.5");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("systemd: notify socket, watchdog 0.2"), std::string::npos) << r.output;
  ASSERT_TRUE(collector.wait_for("STOPPING=1", 2.0));
  const std::vector<Notification> all = collector.received();
  ASSERT_FALSE(all.empty());

  // READY=1 first (with the state of its first periods), once. The watchdog thread may ping
  // before it: it answers to the RT loop's heartbeat, not to the main thread's READY.
  std::size_t first = 0;
  while (first + 1 < all.size() && all[first].text == "WATCHDOG=1") ++first;
  EXPECT_EQ(all[first].text.rfind("READY=1\nSTATUS=", 0), 0u) << all[first].text;
  EXPECT_EQ(count_lines(all, "READY=1"), 1u);
  // STATUS= followed the supervisor up, and down again after STOPPING=1.
  const std::size_t none = all.size();
  std::size_t levitated = none, stopping = none, idle_again = none;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const std::string& t = all[i].text;
    if (t.rfind("STATUS=levitated", 0) == 0 && levitated == none) levitated = i;
    if (t.rfind("STOPPING=1\nSTATUS=stopping: duration reached", 0) == 0) stopping = i;
    if (t.rfind("STATUS=idle", 0) == 0 && stopping != none && i > stopping) idle_again = i;
  }
  EXPECT_LT(levitated, stopping);
  EXPECT_LT(stopping, idle_again);
  EXPECT_EQ(count_lines(all, "STOPPING=1"), 1u);
  // A ping per 100 ms of the daemon's life (1.5 s, then the landing: 0.3 s, at most 2 s); a
  // loaded machine may delay some, never add any.
  const std::size_t pings = count_lines(all, "WATCHDOG=1");
  EXPECT_GE(pings, 5u);
  EXPECT_LE(pings, 36u);
}

// The daemon's thread named "ambd-rt" (daemon_run names it), or -1.
pid_t rt_thread_of(pid_t pid) {
  for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    std::string comm;
    std::getline(std::ifstream(task.path() / "comm"), comm);
    if (comm == "ambd-rt") return static_cast<pid_t>(std::stol(task.path().filename().string()));
  }
  return -1;
}

// What the watchdog saw while one thread of a running daemon was frozen for 1.2 s (six
// watchdog timeouts) by ptrace.
struct FreezeOutcome {
  std::string skipped;                ///< why the freeze could not be done here ("" when it was)
  std::size_t pings_alive = 0;        ///< in the 0.6 s before the freeze
  std::size_t pings_late_frozen = 0;  ///< in the freeze's last 0.7 s
  std::size_t pings_thawed = 0;       ///< in the 0.6 s after it
  bool alive_while_frozen = false;    ///< the process still there, no STOPPING=1
  int exit_code = -1;                 ///< after SIGTERM
  bool stopping_sent = false;
  std::string log;
};

// thread_of: the daemon's pid -> the tid to freeze (or -1).
FreezeOutcome freeze_one_thread(const std::string& name,
                                const std::function<pid_t(pid_t)>& thread_of) {
  FreezeOutcome out;
  Manager m;
  EXPECT_TRUE(m.socket.ok()) << m.socket.path();
  NotifyCollector& collector = m.collector;
  const fs::path log = ambd::test::scratch_path("ambd_notify_cli", name + ".log");

  const std::string config = ambd::test::repo_path("config/ambd.json");
  const pid_t pid = fork();
  EXPECT_GE(pid, 0);
  if (pid < 0) return out;
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    execl(AMBD_BINARY, AMBD_BINARY, "run", "--config", config.c_str(), "--duration-s", "30",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  auto log_text = [&] {
    std::ifstream in(log);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  auto stop_daemon = [&] {
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };

  if (!collector.wait_for("READY=1", 10.0)) {
    ADD_FAILURE() << "no READY=1: " << log_text();
    stop_daemon();
    return out;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  out.pings_alive = count_lines(collector.received(), "WATCHDOG=1");

  const pid_t tid = thread_of(pid);
  if (tid <= 0) {
    ADD_FAILURE() << "no such thread: " << log_text();
    stop_daemon();
    return out;
  }
  if (ptrace(PTRACE_SEIZE, tid, nullptr, nullptr) != 0) {
    out.skipped =
        std::string("ptrace refused here (") + std::strerror(errno) + "): cannot freeze one thread";
    stop_daemon();
    return out;
  }
  EXPECT_EQ(ptrace(PTRACE_INTERRUPT, tid, nullptr, nullptr), 0) << std::strerror(errno);
  int st = 0;
  EXPECT_EQ(waitpid(tid, &st, __WALL), tid);
  EXPECT_TRUE(WIFSTOPPED(st));
  const double frozen_at_s = collector.now_s();

  // The pings owed for the periods before the freeze may still arrive in its first 0.5 s (how
  // many depends on how late a loaded machine runs the pinging thread; the unit tests pin that
  // down), so only the last 0.7 s, seven ping intervals, count.
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  const std::vector<Notification> during = collector.received();
  out.pings_late_frozen = pings_after(during, frozen_at_s + 0.5);
  out.alive_while_frozen = kill(pid, 0) == 0 && count_lines(during, "STOPPING=1") == 0;

  EXPECT_EQ(ptrace(PTRACE_DETACH, tid, nullptr, nullptr), 0) << std::strerror(errno);
  const double thawed_at_s = collector.now_s();
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  out.pings_thawed = pings_after(collector.received(), thawed_at_s);

  out.exit_code = stop_daemon();
  out.stopping_sent = collector.wait_for("STOPPING=1", 2.0);
  out.log = log_text();
  return out;
}

TEST(SystemdNotifyCli, FrozenRtThreadStopsTheWatchdogPings) {
  const FreezeOutcome o = freeze_one_thread("frozen-rt", rt_thread_of);
  if (!o.skipped.empty()) GTEST_SKIP() << o.skipped;
  EXPECT_GE(o.pings_alive, 3u) << o.log;
  EXPECT_EQ(o.pings_late_frozen, 0u) << o.log;
  EXPECT_TRUE(o.alive_while_frozen) << o.log;  // the process, and its main thread, still there
  EXPECT_GE(o.pings_thawed, 2u) << o.log;
  EXPECT_EQ(o.exit_code, 0) << o.log;
  EXPECT_TRUE(o.stopping_sent) << o.log;
}

// The main thread is the one that writes and fsyncs the event log: a disk stall freezes it as
// this does. The rotor is still flown by the RT thread, so the watchdog must go on being fed.
TEST(SystemdNotifyCli, FrozenMainThreadDoesNotStopTheWatchdogPings) {
  const FreezeOutcome o = freeze_one_thread("frozen-main", [](pid_t pid) { return pid; });
  if (!o.skipped.empty()) GTEST_SKIP() << o.skipped;
  EXPECT_GE(o.pings_alive, 3u) << o.log;
  EXPECT_GE(o.pings_late_frozen, 4u) << o.log;  // of seven intervals
  EXPECT_TRUE(o.alive_while_frozen) << o.log;
  EXPECT_EQ(o.exit_code, 0) << o.log;
  EXPECT_TRUE(o.stopping_sent) << o.log;
}

}  // namespace
