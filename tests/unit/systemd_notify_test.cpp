// sd_notify as ambd run sends it, received on a real unix datagram socket given as
// NOTIFY_SOCKET: READY=1 once, STATUS= on change, STOPPING=1 once and nothing after it; and
// from the watchdog thread WATCHDOG=1 at half WATCHDOG_USEC only while the heartbeat advances
// (a frozen loop stops the pings).
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/systemd_notify.hpp"
#include "daemon/watchdog_thread.hpp"
#include "tests/notify_socket.hpp"

namespace ambd::daemon {
namespace {

using test::count_lines;
using test::Notification;
using test::NotifySocket;
using test::ScopedEnv;

LoopStatus running_status(std::uint64_t periods) {
  LoopStatus s;
  s.running = true;
  s.realtime = true;
  s.priority = 80;
  s.periods = periods;
  return s;
}

// The notifier's service manager: the socket, the environment systemd would set, and what
// arrived (drained after every call, as the kernel queues only a few datagrams).
struct Manager {
  NotifySocket socket;
  ScopedEnv notify_socket{"NOTIFY_SOCKET", socket.path()};
  ScopedEnv watchdog_usec;
  ScopedEnv watchdog_pid{"WATCHDOG_PID", std::to_string(getpid())};
  std::vector<Notification> received;

  explicit Manager(double watchdog_s)
      : watchdog_usec("WATCHDOG_USEC", std::to_string(static_cast<long>(watchdog_s * 1e6))) {}
  std::size_t take(double t_s) {
    const std::vector<std::string> now = socket.drain();
    for (const std::string& m : now) received.push_back({t_s, m});
    return now.size();
  }
  [[nodiscard]] std::size_t pings() const { return count_lines(received, "WATCHDOG=1"); }
};

TEST(WatchdogPinger, PingsAtTheIntervalOnlyWhenTheHeartbeatMoved) {
  WatchdogPinger p(0.5);
  EXPECT_FALSE(p.due(0.0, 0));  // the loop has not run a period yet
  EXPECT_TRUE(p.due(0.1, 3));
  EXPECT_FALSE(p.due(0.3, 9));  // moved, but too soon
  EXPECT_TRUE(p.due(0.6, 9));
  EXPECT_FALSE(p.due(1.2, 9));  // time enough, but frozen
  EXPECT_FALSE(p.due(5.0, 9));
  EXPECT_TRUE(p.due(5.1, 10));  // moved again
  EXPECT_THROW(WatchdogPinger(0.0), std::invalid_argument);
}

TEST(SystemdNotifier, ReadsTheWatchdogTimeoutFromTheEnvironment) {
  {
    Manager m(0.25);
    ASSERT_TRUE(m.socket.ok()) << m.socket.path();
    const SystemdNotifier n;
    EXPECT_TRUE(n.enabled());
    ASSERT_TRUE(n.watchdog_timeout_s().has_value());
    EXPECT_DOUBLE_EQ(*n.watchdog_timeout_s(), 0.25);
  }
  {
    // WATCHDOG_PID names another process: the pings are not ours to send.
    Manager m(0.25);
    const ScopedEnv other_pid("WATCHDOG_PID", std::to_string(getpid() + 1));
    EXPECT_FALSE(SystemdNotifier().watchdog_timeout_s().has_value());
  }
  const ScopedEnv no_socket("NOTIFY_SOCKET", "");
  const SystemdNotifier outside;
  EXPECT_FALSE(outside.enabled());
  EXPECT_TRUE(const_cast<SystemdNotifier&>(outside).send("READY=1"));  // a no-op, not an error
}

TEST(ServiceNotifications, ReadyOnceTheLoopRunsThenStatusOnChange) {
  Manager m(10.0);
  ASSERT_TRUE(m.socket.ok());
  SystemdNotifier notifier;
  ServiceNotifications service(notifier);

  LoopStatus starting;  // before the RT thread is in its periods
  service.update(starting);
  starting.running = true;  // set-up done, no period yet
  service.update(starting);
  EXPECT_EQ(m.take(0.01), 0u);
  EXPECT_FALSE(service.ready_sent());

  service.update(running_status(100));
  ASSERT_EQ(m.take(0.02), 1u);  // READY (with its STATUS); the pings are the watchdog thread's
  EXPECT_EQ(m.received[0].text, "READY=1\nSTATUS=idle, zone A, SCHED_FIFO 80");

  service.update(running_status(200));  // same text: nothing new
  EXPECT_EQ(m.take(0.03), 0u);

  LoopStatus levitated = running_status(300);
  levitated.state = supervisor::State::kLevitated;
  service.update(levitated);
  ASSERT_EQ(m.take(0.04), 1u);
  EXPECT_EQ(m.received.back().text, "STATUS=levitated, zone A, SCHED_FIFO 80");

  LoopStatus faulted = running_status(400);
  faulted.state = supervisor::State::kFaulted;
  faulted.latched_trip = supervisor::Reason::kSensorFault;
  faulted.realtime = false;
  faulted.priority = 0;
  service.update(faulted);
  ASSERT_EQ(m.take(0.05), 1u);
  EXPECT_EQ(m.received.back().text,
            "STATUS=faulted, zone A, trip sensor_fault, SCHED_OTHER (no real time)");

  service.stopping("SIGTERM");
  service.stopping("again");  // once
  ASSERT_EQ(m.take(0.06), 1u);
  EXPECT_EQ(m.received.back().text, "STOPPING=1\nSTATUS=stopping: SIGTERM");
  // The landing still shows.
  LoopStatus landing = running_status(600);
  landing.state = supervisor::State::kLanding;
  service.update(landing);
  ASSERT_EQ(m.take(20.0), 1u);
  EXPECT_EQ(m.received.back().text, "STATUS=landing, zone A, SCHED_FIFO 80");
  EXPECT_EQ(count_lines(m.received, "READY=1"), 1u);
  EXPECT_EQ(count_lines(m.received, "STOPPING=1"), 1u);
}

TEST(ServiceNotifications, NoReadyAfterStopping) {
  Manager m(10.0);
  ASSERT_TRUE(m.socket.ok());
  SystemdNotifier notifier;
  ServiceNotifications service(notifier);
  service.stopping("SIGTERM before the loop ran");
  service.update(running_status(100));
  m.take(0.1);
  ASSERT_EQ(m.received.size(), 1u);
  EXPECT_EQ(m.received[0].text.rfind("STOPPING=1\n", 0), 0u);
  EXPECT_FALSE(service.ready_sent());
}

// The watchdog thread on a real clock (WATCHDOG_USEC 100 ms: a ping per 50 ms while the
// heartbeat moves). The bounds are generous: they tell a thread that pings from one that does
// not, not how punctual it is on a loaded machine.
TEST(WatchdogThread, PingsWhileTheHeartbeatMovesAndStopsWithIt) {
  Manager m(0.1);
  ASSERT_TRUE(m.socket.ok());
  std::atomic<std::uint64_t> heartbeat{0};
  WatchdogThread watchdog(heartbeat);
  ASSERT_TRUE(watchdog.running());
  const auto sleep_ms = [](int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); };
  for (int k = 0; k < 50; ++k) {  // 0.5 s alive
    heartbeat.fetch_add(100);
    sleep_ms(10);
    m.take(0.0);
  }
  const std::size_t alive = m.pings();
  EXPECT_GE(alive, 3u);
  EXPECT_LE(alive, 11u);  // never faster than one per interval
  sleep_ms(600);          // frozen: at most the ping that attests the last periods
  m.take(0.0);
  const std::size_t frozen = m.pings();
  EXPECT_LE(frozen, alive + 1);
  EXPECT_EQ(watchdog.pings(), frozen);
  heartbeat.fetch_add(1);  // it moves again: so do the pings
  sleep_ms(200);
  m.take(0.0);
  EXPECT_GT(m.pings(), frozen);
  watchdog.stop();
  EXPECT_FALSE(watchdog.running());
  EXPECT_EQ(watchdog.failures(), 0u);
}

TEST(WatchdogThread, NoWatchdogNoThread) {
  NotifySocket socket;
  const ScopedEnv notify_socket("NOTIFY_SOCKET", socket.path());
  const ScopedEnv no_watchdog("WATCHDOG_USEC", "");
  std::atomic<std::uint64_t> heartbeat{1};
  WatchdogThread watchdog(heartbeat);
  EXPECT_FALSE(watchdog.running());
}

}  // namespace
}  // namespace ambd::daemon
