#pragma once
// A fixed-bin histogram of durations (wake-up latency, compute time): 1 us bins up to
// kBins us, one overflow bin, and the exact maximum. Adding is real-time safe; the
// percentiles scan the bins (O(kBins)), so the loop asks for them only when it publishes.
#include <array>
#include <cstddef>
#include <cstdint>

namespace ambd::daemon {

/// The upper bounds [us] of the wake-up latency's Prometheus histogram (GET /metrics): the
/// loop publishes how many periods fell below each.
inline constexpr std::array<std::size_t, 9> kLatencyBucketBounds_us{5,   10,  20,   50,  100,
                                                                    200, 500, 1000, 2000};

class LatencyHistogram {
 public:
  static constexpr std::size_t kBins = 2000;  // 0..2 ms in 1 us bins

  /// Real-time safe.
  void add(double seconds) noexcept {
    const double us = seconds > 0.0 ? seconds * 1e6 : 0.0;
    const std::size_t bin = us < static_cast<double>(kBins) ? static_cast<std::size_t>(us) : kBins;
    ++bins_[bin];
    ++count_;
    if (seconds > max_s_) max_s_ = seconds;
    sum_s_ += seconds > 0.0 ? seconds : 0.0;
  }

  /// The upper edge [s] of the bin holding quantile q in (0, 1]; the max if it overflowed.
  [[nodiscard]] double quantile_s(double q) const noexcept {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < kBins; ++b) {
      seen += bins_[b];
      if (seen >= rank) return static_cast<double>(b + 1) * 1e-6;
    }
    return max_s_;
  }
  [[nodiscard]] double max_s() const noexcept { return max_s_; }
  [[nodiscard]] double mean_s() const noexcept {
    return count_ == 0 ? 0.0 : sum_s_ / static_cast<double>(count_);
  }
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] double sum_s() const noexcept { return sum_s_; }
  /// For each of bounds_us (ascending, at most kBins): the count of durations below it,
  /// cumulative. One pass over the bins; real-time safe.
  template <std::size_t N>
  void counts_below(const std::array<std::size_t, N>& bounds_us,
                    std::array<std::uint64_t, N>& counts) const noexcept {
    std::uint64_t seen = 0;
    std::size_t bin = 0;
    for (std::size_t k = 0; k < N; ++k) {
      for (; bin < bounds_us[k] && bin < kBins; ++bin) seen += bins_[bin];
      counts[k] = seen;
    }
  }

 private:
  std::array<std::uint64_t, kBins + 1> bins_{};
  std::uint64_t count_ = 0;
  double max_s_ = 0.0;
  double sum_s_ = 0.0;
};

}  // namespace ambd::daemon
