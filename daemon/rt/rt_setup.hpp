#pragma once
// Real-time set-up of the calling thread (after ros2_control_node and the LF RT HOWTO):
// mlockall, a prefaulted stack, CPU affinity, SCHED_FIFO at the configured priority. Every
// call's return value is checked; what was refused is reported, never silently ignored.
// Not real-time safe (it is the set-up): call once, at the top of the RT thread.
#include <string>
#include <vector>

namespace ambd::daemon {

struct RtSetupRequest {
  int priority = 80;  ///< SCHED_FIFO priority, 1..99
  int cpu = -1;       ///< pin to this CPU; -1: leave the affinity alone
  std::size_t prefault_stack_bytes = 256 * 1024;
};

struct RtSetupResult {
  bool memory_locked = false;         ///< mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  bool pinned = false;                ///< the affinity was set (or none was asked)
  bool fifo = false;                  ///< the thread runs SCHED_FIFO at the priority asked
  int priority = 0;                   ///< the priority it runs at (0 for SCHED_OTHER)
  std::vector<std::string> problems;  ///< one line per refused step, with errno's text

  /// True when the thread got everything asked (real time).
  [[nodiscard]] bool realtime() const noexcept { return memory_locked && pinned && fifo; }
};

RtSetupResult setup_realtime_thread(const RtSetupRequest& request);

}  // namespace ambd::daemon
