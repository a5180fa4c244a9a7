#pragma once
// "The condition has held for at least dwell_s", on the injected clock.
#include "supervisor/clock.hpp"

namespace ambd::supervisor {

class DwellTimer {
 public:
  /// Real-time safe: feeds the condition at now_s. A false condition restarts the timer.
  void update(bool condition, double now_s) noexcept {
    if (!condition) {
      active_ = false;
    } else if (!active_) {
      active_ = true;
      since_s_ = now_s;
    }
  }
  void reset() noexcept { active_ = false; }

  /// True if the condition has held continuously since at least dwell_s before now_s (with
  /// dwell_s = 0: since the update that saw it first).
  [[nodiscard]] bool held_for(double dwell_s, double now_s) const noexcept {
    return active_ && reached(now_s, since_s_ + dwell_s);
  }
  [[nodiscard]] bool active() const noexcept { return active_; }
  [[nodiscard]] double elapsed_s(double now_s) const noexcept {
    return active_ ? now_s - since_s_ : 0.0;
  }

 private:
  bool active_ = false;
  double since_s_ = 0.0;
};

}  // namespace ambd::supervisor
