#include "daemon/watchdog_thread.hpp"

#include <pthread.h>

#include <chrono>

namespace ambd::daemon {

WatchdogThread::WatchdogThread(const std::atomic<std::uint64_t>& heartbeat)
    : heartbeat_(heartbeat) {
  const auto timeout_s = notifier_.watchdog_timeout_s();
  if (!timeout_s) return;
  // sd_watchdog_enabled(3) advises pinging at half the timeout; looking four times per
  // interval keeps a ping at most a quarter interval late.
  const double interval_s = *timeout_s / 2.0;
  thread_ = std::thread([this, interval_s] { run(interval_s); });
  (void)pthread_setname_np(thread_.native_handle(), "ambd-watchdog");
}

WatchdogThread::~WatchdogThread() {
  stop();
}

void WatchdogThread::stop() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void WatchdogThread::run(double interval_s) {
  WatchdogPinger pinger(interval_s);
  const auto look_every = std::chrono::duration<double>(interval_s / 4.0);
  const auto started = std::chrono::steady_clock::now();
  std::unique_lock lock(mutex_);
  while (!wake_.wait_for(lock, look_every, [this] { return stopping_; })) {
    const double now_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (!pinger.due(now_s, heartbeat_.load(std::memory_order_relaxed))) continue;
    // Counted, not logged: a log line is I/O that can block (the main thread reports it).
    (notifier_.send("WATCHDOG=1") ? pings_ : failures_).fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace ambd::daemon
