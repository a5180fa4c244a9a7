#include "control/dsp/stepped_sine.hpp"

#include <cmath>
#include <numbers>

namespace ambd::control {
namespace {

struct Layout {
  std::uint32_t periods = 0;        // per block
  std::uint32_t block_samples = 0;  // N: P whole periods
  std::uint64_t settle_samples = 0;
};

// The block of P periods in N samples nearest the asked frequency; false if none fits.
bool layout_of(double frequency_hz, double ts_s, const SteppedSineSettings& s,
               Layout& out) noexcept {
  if (!(ts_s > 0.0) || !std::isfinite(ts_s) || !(frequency_hz > 0.0) ||
      !(frequency_hz < 0.45 / ts_s) || s.blocks < 2 || s.blocks > kMaxSineBlocks ||
      s.block_periods < 1 || !(s.settle_periods >= 0.0) || !(s.settle_min_s >= 0.0) ||
      !(s.block_min_s >= 0.0) ||
      !std::isfinite(s.settle_periods + s.settle_min_s + s.block_min_s)) {
    return false;
  }
  const double periods = std::max<double>(s.block_periods, std::ceil(s.block_min_s * frequency_hz));
  const double samples = std::round(periods / (frequency_hz * ts_s));
  // Above 2 samples a period the cross terms cancel; 2^31 samples bounds the sums' count.
  if (periods > 1e6 || !(samples > 2.0 * periods) || samples > 2147483647.0) return false;
  out.periods = static_cast<std::uint32_t>(periods);
  out.block_samples = static_cast<std::uint32_t>(samples);
  const double settle_s = std::max(s.settle_periods / frequency_hz, s.settle_min_s);
  out.settle_samples = static_cast<std::uint64_t>(std::ceil(settle_s / ts_s));
  return true;
}

}  // namespace

std::complex<double> SineCorrelation::phasor(SineChannel c, std::uint32_t b) const noexcept {
  const auto ch = static_cast<std::size_t>(c);
  double cs = 0.0;
  double sn = 0.0;
  std::uint32_t n = 0;
  const std::uint32_t first = b >= blocks ? 0 : b;
  const std::uint32_t last = b >= blocks ? blocks : b + 1;
  for (std::uint32_t i = first; i < last && i < kMaxSineBlocks; ++i) {
    cs += cos_sum[i][ch];
    sn += sin_sum[i][ch];
    n += block_samples;
  }
  if (n == 0) return {};
  // x = Re(X e^{j theta}) = Xr cos - Xi sin: sum x cos = N Xr / 2, sum x sin = -N Xi / 2.
  return {2.0 * cs / n, -2.0 * sn / n};
}

bool SteppedSine::start(double frequency_hz, double ts_s,
                        const SteppedSineSettings& settings) noexcept {
  running_ = false;
  unit_ = 0.0;
  Layout l;
  if (!layout_of(frequency_hz, ts_s, settings, l)) return false;
  result_ = SineCorrelation{};
  result_.block_samples = l.block_samples;
  result_.blocks = settings.blocks;
  result_.frequency_hz = l.periods / (l.block_samples * ts_s);
  periods_per_block_ = l.periods;
  settle_samples_ = l.settle_samples;
  k_ = 0;
  running_ = true;
  update_unit();
  return true;
}

double SteppedSine::duration_s(double frequency_hz, double ts_s,
                               const SteppedSineSettings& settings) noexcept {
  Layout l;
  if (!layout_of(frequency_hz, ts_s, settings, l)) return 0.0;
  return static_cast<double>(l.settle_samples + std::uint64_t{l.block_samples} * settings.blocks) *
         ts_s;
}

void SteppedSine::update_unit() noexcept {
  // theta from the sample's place in its block: exact, whatever the run's length.
  const std::uint64_t j = k_ % result_.block_samples;
  const double theta = 2.0 * std::numbers::pi * static_cast<double>(periods_per_block_) *
                       static_cast<double>(j) / static_cast<double>(result_.block_samples);
  unit_ = std::sin(theta);
  cos_ = std::cos(theta);
}

bool SteppedSine::record(const std::array<double, kSineChannels>& x) noexcept {
  if (!running_) return false;
  if (k_ >= settle_samples_) {
    const std::uint64_t block = (k_ - settle_samples_) / result_.block_samples;
    if (block < result_.blocks) {
      for (std::size_t c = 0; c < kSineChannels; ++c) {
        result_.cos_sum[block][c] += x[c] * cos_;
        result_.sin_sum[block][c] += x[c] * unit_;
      }
    }
  }
  ++k_;
  if (k_ >= total_samples()) {
    running_ = false;
    unit_ = 0.0;
    return true;
  }
  update_unit();
  return false;
}

}  // namespace ambd::control
