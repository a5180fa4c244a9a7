#pragma once
// The systemd watchdog's pings (WATCHDOG=1), from a thread that does nothing else: no file I/O
// and no lock shared with the threads that do it, so a disk stall on the main thread (the event
// log's fsync, a trip capture) cannot get a levitated rotor's daemon killed. The pings are
// gated on the RT loop's heartbeat only (WatchdogPinger): a frozen RT thread starves them, a
// frozen main thread does not. Not real-time safe (sd_notify); never the RT thread.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

#include "daemon/systemd_notify.hpp"

namespace ambd::daemon {

class WatchdogThread {
 public:
  /// Starts the thread ("ambd-watchdog") when systemd expects pings from this process
  /// (WATCHDOG_USEC); otherwise does nothing. heartbeat (RtLoop::heartbeat()) must outlive it.
  /// The thread inherits the caller's signal mask: start it after blocking the signals.
  explicit WatchdogThread(const std::atomic<std::uint64_t>& heartbeat);
  WatchdogThread(const WatchdogThread&) = delete;
  WatchdogThread& operator=(const WatchdogThread&) = delete;
  /// stop().
  ~WatchdogThread();

  /// Ends the pings and joins the thread. Idempotent.
  void stop();
  [[nodiscard]] bool running() const noexcept { return thread_.joinable(); }
  [[nodiscard]] std::uint64_t pings() const noexcept {
    return pings_.load(std::memory_order_relaxed);
  }
  /// Pings sd_notify refused (any thread may ask).
  [[nodiscard]] std::uint64_t failures() const noexcept {
    return failures_.load(std::memory_order_relaxed);
  }

 private:
  void run(double interval_s);

  const std::atomic<std::uint64_t>& heartbeat_;
  SystemdNotifier notifier_;  // its own: the main thread's sends STATUS= on another
  std::mutex mutex_;          // only for the stop wake-up, shared with nobody else
  std::condition_variable wake_;
  bool stopping_ = false;
  std::atomic<std::uint64_t> pings_{0};
  std::atomic<std::uint64_t> failures_{0};
  std::thread thread_;
};

}  // namespace ambd::daemon
