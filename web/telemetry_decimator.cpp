#include "web/telemetry_decimator.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ambd::web {

std::size_t TelemetryDecimator::factor_for(double input_rate_hz, double min_output_rate_hz) {
  if (!(input_rate_hz > 0.0) || !(min_output_rate_hz > 0.0)) return 1;
  const double f = std::floor(input_rate_hz / min_output_rate_hz);
  return f < 1.0 ? 1 : static_cast<std::size_t>(f);
}

TelemetryDecimator::TelemetryDecimator(std::size_t factor, std::size_t taps, double cutoff_fraction)
    : factor_(factor) {
  if (factor == 0) throw std::invalid_argument("decimator: factor must be >= 1");
  if (factor == 1) {
    taps_.assign(1, 1.0);
  } else {
    if (taps < 3 || taps % 2 == 0) throw std::invalid_argument("decimator: taps must be odd, >= 3");
    if (!(cutoff_fraction > 0.0 && cutoff_fraction <= 1.0)) {
      throw std::invalid_argument("decimator: cutoff_fraction must be in (0, 1]");
    }
    // Cut-off as a fraction of the input sample rate.
    const double fc = cutoff_fraction * 0.5 / static_cast<double>(factor);
    const double mid = static_cast<double>(taps - 1) / 2.0;
    const double pi = std::numbers::pi;
    taps_.resize(taps);
    double sum = 0.0;
    for (std::size_t n = 0; n < taps; ++n) {
      const double k = static_cast<double>(n) - mid;
      const double sinc = k == 0.0 ? 2.0 * fc : std::sin(2.0 * pi * fc * k) / (pi * k);
      const double w =
          0.42 - 0.5 * std::cos(2.0 * pi * static_cast<double>(n) / static_cast<double>(taps - 1)) +
          0.08 * std::cos(4.0 * pi * static_cast<double>(n) / static_cast<double>(taps - 1));
      taps_[n] = sinc * w;
      sum += taps_[n];
    }
    for (double& t : taps_) t /= sum;
  }
  history_.assign(taps_.size(), Sample{});
}

bool TelemetryDecimator::push(const Sample& in, Sample& out) {
  history_[next_] = in;
  next_ = (next_ + 1) % history_.size();
  if (filled_ < history_.size()) ++filled_;
  if (++phase_ < factor_) return false;
  phase_ = 0;
  if (filled_ < history_.size()) return false;  // the filter's first outputs would be ramps
  out.fill(0.0);
  // The oldest sample is at next_ (the slot about to be overwritten).
  std::size_t slot = next_;
  for (const double tap : taps_) {
    const Sample& s = history_[slot];
    for (std::size_t c = 0; c < kChannels; ++c) out[c] += tap * s[c];
    slot = slot + 1 == history_.size() ? 0 : slot + 1;
  }
  return true;
}

void TelemetryDecimator::reset() {
  next_ = 0;
  filled_ = 0;
  phase_ = 0;
}

}  // namespace ambd::web
