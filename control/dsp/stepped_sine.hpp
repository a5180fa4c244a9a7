#pragma once
// One frequency of a stepped-sine test (ISO 14839-3's method for the sensitivity function):
// the excitation sin(theta_k) is held at one frequency, the loop is left to settle, then
// every channel x is correlated with the excitation's phase, sum x cos(theta_k) and
// sum x sin(theta_k), over whole periods, block by block. The frequency is moved to the
// nearest one whose block of P periods is a whole number N of samples, so the sums are exact
// (the cross terms of a sampled sine cancel over whole periods) and theta_k = 2 pi P (k mod N)
// / N never drifts. RT-safe: no allocation, no exceptions, O(channels) per sample.
#include <array>
#include <complex>
#include <cstddef>
#include <cstdint>

namespace ambd::control {

/// The channels a test correlates: the excitation it added, the displacement the sensor gave,
/// the current the loop commanded.
inline constexpr std::size_t kSineChannels = 3;
enum class SineChannel : std::uint8_t { kExcitation = 0, kDisplacement = 1, kCurrent = 2 };
inline constexpr std::size_t kMaxSineBlocks = 8;

struct SteppedSineSettings {
  /// Settling before the first block: this many periods, and at least settle_min_s.
  double settle_periods = 10.0;
  double settle_min_s = 0.05;
  /// One block: at least this many periods and at least block_min_s of them.
  std::uint32_t block_periods = 4;
  double block_min_s = 0.02;
  /// Blocks per frequency (their spread is the point's confidence), 2 .. kMaxSineBlocks.
  std::uint32_t blocks = 4;
};

/// One frequency's sums: per block, per channel, sum x cos(theta) and sum x sin(theta).
struct SineCorrelation {
  double frequency_hz = 0.0;  ///< the exact frequency excited (whole periods per block)
  std::uint32_t block_samples = 0;
  std::uint32_t blocks = 0;
  std::array<std::array<double, kSineChannels>, kMaxSineBlocks> cos_sum{};
  std::array<std::array<double, kSineChannels>, kMaxSineBlocks> sin_sum{};

  /// Channel c's phasor over block b (all blocks: b = blocks): X with x = Re(X e^{j theta}),
  /// so the excitation sin(theta) itself is -j.
  [[nodiscard]] std::complex<double> phasor(SineChannel c, std::uint32_t b) const noexcept;
};

class SteppedSine {
 public:
  /// Starts frequency_hz at sample period ts_s. False (nothing started) unless
  /// 0 < frequency_hz < 0.45 / ts_s and the settings are in range.
  bool start(double frequency_hz, double ts_s, const SteppedSineSettings& settings) noexcept;

  /// The excitation's unit value at this sample, sin(theta_k); 0 once done.
  [[nodiscard]] double unit() const noexcept { return unit_; }
  /// Records this sample's channels (the sample unit() was added to), then moves on.
  /// Returns true on the sample that completes the last block.
  bool record(const std::array<double, kSineChannels>& x) noexcept;

  [[nodiscard]] bool running() const noexcept { return running_; }
  [[nodiscard]] const SineCorrelation& result() const noexcept { return result_; }
  /// Samples from start to the end of the last block.
  [[nodiscard]] std::uint64_t total_samples() const noexcept {
    return settle_samples_ + static_cast<std::uint64_t>(result_.block_samples) * result_.blocks;
  }
  /// The whole test of one frequency in seconds, without running it (for a plan's duration).
  [[nodiscard]] static double duration_s(double frequency_hz, double ts_s,
                                         const SteppedSineSettings& settings) noexcept;

 private:
  void update_unit() noexcept;

  SineCorrelation result_{};
  std::uint32_t periods_per_block_ = 0;
  std::uint64_t settle_samples_ = 0;
  std::uint64_t k_ = 0;  // samples since start
  double unit_ = 0.0;
  double cos_ = 0.0;
  bool running_ = false;
};

}  // namespace ambd::control
