// sd_notify as ambd run sends it, received on a real unix datagram socket given as
// NOTIFY_SOCKET: READY=1 once, STATUS= on change, WATCHDOG=1 at half WATCHDOG_USEC only while the
// heartbeat advances (a frozen loop stops the pings), STOPPING=1 once and nothing after it.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/systemd_notify.hpp"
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
  service.update(0.0, starting);
  starting.running = true;  // set-up done, no period yet
  service.update(0.01, starting);
  EXPECT_EQ(m.take(0.01), 0u);
  EXPECT_FALSE(service.ready_sent());

  service.update(0.02, running_status(100));
  ASSERT_EQ(m.take(0.02), 2u);  // READY (with its STATUS), and the first ping
  EXPECT_EQ(m.received[0].text, "READY=1\nSTATUS=idle, zone A, SCHED_FIFO 80");
  EXPECT_EQ(m.received[1].text, "WATCHDOG=1");

  service.update(0.03, running_status(200));  // same text: nothing new
  EXPECT_EQ(m.take(0.03), 0u);

  LoopStatus levitated = running_status(300);
  levitated.state = supervisor::State::kLevitated;
  service.update(0.04, levitated);
  ASSERT_EQ(m.take(0.04), 1u);
  EXPECT_EQ(m.received.back().text, "STATUS=levitated, zone A, SCHED_FIFO 80");

  LoopStatus faulted = running_status(400);
  faulted.state = supervisor::State::kFaulted;
  faulted.latched_trip = supervisor::Reason::kSensorFault;
  faulted.realtime = false;
  faulted.priority = 0;
  service.update(0.05, faulted);
  ASSERT_EQ(m.take(0.05), 1u);
  EXPECT_EQ(m.received.back().text,
            "STATUS=faulted, zone A, trip sensor_fault, SCHED_OTHER (no real time)");

  service.stopping("SIGTERM");
  service.stopping("again");  // once
  ASSERT_EQ(m.take(0.06), 1u);
  EXPECT_EQ(m.received.back().text, "STOPPING=1\nSTATUS=stopping: SIGTERM");
  // The landing still shows, and the loop's heartbeat still feeds the watchdog.
  LoopStatus landing = running_status(600);
  landing.state = supervisor::State::kLanding;
  service.update(20.0, landing);
  ASSERT_EQ(m.take(20.0), 2u);
  EXPECT_EQ(m.received[m.received.size() - 2].text, "STATUS=landing, zone A, SCHED_FIFO 80");
  EXPECT_EQ(m.received.back().text, "WATCHDOG=1");
  EXPECT_EQ(count_lines(m.received, "READY=1"), 1u);
  EXPECT_EQ(count_lines(m.received, "STOPPING=1"), 1u);
}

TEST(ServiceNotifications, NoReadyAfterStopping) {
  Manager m(10.0);
  ASSERT_TRUE(m.socket.ok());
  SystemdNotifier notifier;
  ServiceNotifications service(notifier);
  service.stopping("SIGTERM before the loop ran");
  service.update(0.1, running_status(100));
  m.take(0.1);
  ASSERT_EQ(m.received.size(), 1u);
  EXPECT_EQ(m.received[0].text.rfind("STOPPING=1\n", 0), 0u);
  EXPECT_FALSE(service.ready_sent());
}

// The frozen-loop case: the heartbeat (the loop's period count in its snapshot) advances for
// 1 s of an injected clock, then stops. With WATCHDOG_USEC = 100 ms the pings come every 50 ms
// while it moves and stop with it, however long the main loop keeps polling.
TEST(ServiceNotifications, AFrozenHeartbeatStopsTheWatchdogPings) {
  Manager m(0.1);
  ASSERT_TRUE(m.socket.ok());
  SystemdNotifier notifier;
  ServiceNotifications service(notifier);

  const double poll_s = 0.02;  // the main loop's poll in daemon_run
  const double freeze_at_s = 1.0;
  std::uint64_t periods = 0;
  std::size_t pings_at_freeze = 0;
  double last_ping_s = -1.0;
  for (int k = 1; k <= 150; ++k) {  // 3 s
    const double t = k * poll_s;
    if (t <= freeze_at_s) periods += 200;  // 10 kHz
    service.update(t, running_status(periods));
    const std::size_t before = m.pings();
    m.take(t);
    if (m.pings() > before) last_ping_s = t;
    if (t <= freeze_at_s) pings_at_freeze = m.pings();
  }
  // Alive: a ping per 50 ms (the 20 ms poll rounds each interval up to 60 ms): 1 s / 60 ms.
  EXPECT_GE(pings_at_freeze, 16u);
  EXPECT_LE(pings_at_freeze, 21u);
  // Frozen for 2 s, 40 ping intervals: at most the one ping that attests the last periods
  // (the loop moved since the ping before it), within one interval and a poll of the freeze;
  // so systemd sees the freeze within 1.5 x WatchdogSec (+ a poll).
  EXPECT_LE(m.pings(), pings_at_freeze + 1);
  EXPECT_LE(last_ping_s, freeze_at_s + 0.05 + poll_s + 1e-9);
  EXPECT_EQ(service.watchdog_pings(), m.pings());

  // The loop comes back: so do the pings.
  const std::size_t pings_frozen = m.pings();
  service.update(3.1, running_status(periods + 1));
  m.take(3.1);
  EXPECT_EQ(m.pings(), pings_frozen + 1);
}

TEST(ServiceNotifications, NoWatchdogNoPings) {
  NotifySocket socket;
  const ScopedEnv notify_socket("NOTIFY_SOCKET", socket.path());
  const ScopedEnv no_watchdog("WATCHDOG_USEC", "");
  SystemdNotifier notifier;
  EXPECT_FALSE(notifier.watchdog_timeout_s().has_value());
  ServiceNotifications service(notifier);
  std::vector<Notification> got;
  for (int k = 1; k <= 50; ++k) {
    service.update(k * 0.1, running_status(static_cast<std::uint64_t>(k) * 1000));
    for (std::string& s : socket.drain()) got.push_back({0.0, std::move(s)});
  }
  EXPECT_EQ(count_lines(got, "READY=1"), 1u);
  EXPECT_EQ(count_lines(got, "WATCHDOG=1"), 0u);
}

}  // namespace
}  // namespace ambd::daemon
