#pragma once
// The peak of a signal over the recent past, for the ISO 14839-2 zones (which judge the peak
// displacement, not the instantaneous one: an elliptic orbit's radius dips twice a revolution).
// Two buckets of window_s each: the peak covers between window_s and 2 window_s of history, with
// O(1) work and no buffer.
#include <algorithm>

#include "supervisor/clock.hpp"

namespace ambd::supervisor {

class WindowPeak {
 public:
  explicit WindowPeak(double window_s) noexcept : window_s_(window_s) {}

  /// Real-time safe. value must be finite and >= 0.
  void push(double value, double now_s) noexcept {
    if (!started_) {
      started_ = true;
      bucket_start_s_ = now_s;
    } else if (reached(now_s, bucket_start_s_ + window_s_)) {
      previous_ = reached(now_s, bucket_start_s_ + 2.0 * window_s_) ? 0.0 : current_;
      current_ = 0.0;
      bucket_start_s_ = now_s;
    }
    current_ = std::max(current_, value);
  }
  void reset() noexcept {
    started_ = false;
    current_ = previous_ = 0.0;
  }
  [[nodiscard]] double peak() const noexcept { return std::max(current_, previous_); }

 private:
  double window_s_;
  bool started_ = false;
  double bucket_start_s_ = 0.0;
  double current_ = 0.0;
  double previous_ = 0.0;
};

}  // namespace ambd::supervisor
