#pragma once
// What `ambd run` tells systemd (Type=notify, WatchdogSec=; sd_notify(3)): READY=1 once the RT
// loop runs its periods, STATUS= with the supervisor state, STOPPING=1 on shutdown, from the
// main thread and the loop's status snapshot; WATCHDOG=1 only while the RT loop's heartbeat
// advances, from a thread of its own (watchdog_thread.hpp) with WatchdogPinger's rule. sd_notify
// opens a socket and can block on a full queue, neither of which the RT thread may do. Not
// real-time safe.
#include <cstdint>
#include <optional>
#include <string>

#include "daemon/rt/rt_loop.hpp"

namespace ambd::daemon {

/// The channel to the service manager, as systemd hands it over: NOTIFY_SOCKET, WATCHDOG_USEC
/// (and WATCHDOG_PID). Outside systemd (no NOTIFY_SOCKET) every send is a no-op.
class SystemdNotifier {
 public:
  /// Reads the environment once; leaves it as it is.
  SystemdNotifier();

  /// NOTIFY_SOCKET is set: notifications go somewhere.
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  /// WATCHDOG_USEC [s] when the manager expects pings from this process (sd_watchdog_enabled).
  [[nodiscard]] std::optional<double> watchdog_timeout_s() const noexcept { return watchdog_s_; }

  /// Sends newline-separated assignments ("READY=1\nSTATUS=idle"). True when sent, or when
  /// there is nobody to send to; false (and errno's text in error()) when sending failed.
  bool send(const std::string& assignments);
  [[nodiscard]] const std::string& error() const noexcept { return error_; }

 private:
  bool enabled_ = false;
  std::optional<double> watchdog_s_;
  std::string error_;
};

/// When to ping the watchdog: at most once per interval, and only if the heartbeat (a counter
/// the RT loop advances) has moved since the previous ping, so a frozen RT thread starves the
/// watchdog even though the thread that pings is fine. Pure, on an injected clock.
class WatchdogPinger {
 public:
  /// interval_s > 0: sd_watchdog_enabled(3) advises half the watchdog timeout.
  explicit WatchdogPinger(double interval_s);

  /// True when a ping is due at now_s: none yet or interval_s since the last, and the heartbeat
  /// differs from its value at the last ping (from 0 before the first). Records the ping.
  [[nodiscard]] bool due(double now_s, std::uint64_t heartbeat) noexcept;

  [[nodiscard]] double interval_s() const noexcept { return interval_s_; }

 private:
  double interval_s_;
  bool pinged_ = false;
  double last_ping_s_ = 0.0;
  std::uint64_t last_heartbeat_ = 0;
};

/// The STATUS= text of a snapshot: "levitated, zone A, SCHED_FIFO 80", with the latched trip
/// when there is one and "SCHED_OTHER (no real time)" when real time was refused.
[[nodiscard]] std::string service_status_text(const LoopStatus& status);

/// The daemon's notifications but the watchdog's, fed with the newest status snapshot at each
/// main-loop poll.
class ServiceNotifications {
 public:
  /// Borrows notifier.
  explicit ServiceNotifications(SystemdNotifier& notifier) : notifier_(notifier) {}

  /// READY=1 (with the first STATUS=) the first time status shows the loop in its periods;
  /// after that STATUS= whenever its text changes. After stopping() too (the landing shows in
  /// STATUS=), but READY=1 never comes after STOPPING=1.
  void update(const LoopStatus& status);

  /// STOPPING=1 with STATUS= why. Once.
  void stopping(const std::string& why);

  [[nodiscard]] bool ready_sent() const noexcept { return ready_; }

 private:
  void send(const std::string& assignments);

  SystemdNotifier& notifier_;
  bool ready_ = false;
  bool stopping_ = false;
  bool failure_logged_ = false;
  std::string last_status_;
};

}  // namespace ambd::daemon
