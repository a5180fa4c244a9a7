#pragma once
// An alarm that is raised the moment its condition holds and cleared only after the condition
// has been absent for clear_s (a latched clear condition: a signal hovering at a threshold
// raises one alarm, not one per crossing).
#include <cstdint>

#include "supervisor/clock.hpp"

namespace ambd::supervisor {

enum class AlarmChange : std::uint8_t { kNone, kRaised, kCleared };

class AlarmLatch {
 public:
  /// Real-time safe: feeds the condition at now_s; says whether the alarm changed.
  AlarmChange update(bool condition, double now_s, double clear_s) noexcept {
    if (condition) {
      last_seen_s_ = now_s;
      if (active_) return AlarmChange::kNone;
      active_ = true;
      return AlarmChange::kRaised;
    }
    if (active_ && reached(now_s, last_seen_s_ + clear_s)) {
      active_ = false;
      return AlarmChange::kCleared;
    }
    return AlarmChange::kNone;
  }
  [[nodiscard]] bool active() const noexcept { return active_; }

 private:
  bool active_ = false;
  double last_seen_s_ = 0.0;
};

}  // namespace ambd::supervisor
