#include "daemon/systemd_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace ambd::daemon {

SystemdNotifier::SystemdNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  // > 0: WATCHDOG_USEC is set (and WATCHDOG_PID, if set, is this process).
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    watchdog_s_ = static_cast<double>(usec) * 1e-6;
  }
}

bool SystemdNotifier::send(const std::string& assignments) {
  if (!enabled_) return true;
  const int r = sd_notify(0, assignments.c_str());
  if (r < 0) {
    error_ = std::strerror(-r);
    return false;
  }
  return true;
}

WatchdogPinger::WatchdogPinger(double interval_s) : interval_s_(interval_s) {
  if (!(interval_s > 0.0)) throw std::invalid_argument("watchdog ping interval must be > 0");
}

bool WatchdogPinger::due(double now_s, std::uint64_t heartbeat) noexcept {
  if (heartbeat == last_heartbeat_) return false;  // the loop has not moved: let it starve
  if (pinged_ && now_s - last_ping_s_ < interval_s_) return false;
  pinged_ = true;
  last_ping_s_ = now_s;
  last_heartbeat_ = heartbeat;
  return true;
}

std::string service_status_text(const LoopStatus& s) {
  std::string text(supervisor::to_string(s.state));
  text += ", zone ";
  text += control::to_string(s.zone);
  if (s.latched_trip != supervisor::Reason::kNone) {
    text += ", trip ";
    text += supervisor::to_string(s.latched_trip);
  }
  text += s.realtime ? ", SCHED_FIFO " + std::to_string(s.priority)
                     : std::string(", SCHED_OTHER (no real time)");
  return text;
}

void ServiceNotifications::send(const std::string& assignments) {
  if (notifier_.send(assignments) || failure_logged_) return;
  // One line is enough: the manager's side is gone or stuck, and repeating it floods the log.
  failure_logged_ = true;
  std::fprintf(stderr, "<4>ambd: sd_notify failed (%s); further failures not logged\n",
               notifier_.error().c_str());
}

void ServiceNotifications::update(const LoopStatus& status) {
  if (!ready_) {
    if (stopping_ || !status.running || status.periods == 0) return;
    ready_ = true;
    last_status_ = service_status_text(status);
    send("READY=1\nSTATUS=" + last_status_);
  } else if (std::string text = service_status_text(status); text != last_status_) {
    last_status_ = std::move(text);
    send("STATUS=" + last_status_);
  }
}

void ServiceNotifications::stopping(const std::string& why) {
  if (stopping_) return;
  stopping_ = true;
  send("STOPPING=1\nSTATUS=stopping: " + why);
}

}  // namespace ambd::daemon
