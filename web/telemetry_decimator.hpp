#pragma once
// The stream's decimation (docs/web-api.md, "Stream"): the loop's rate down to a band of at
// least 2 kHz, once, on the telemetry thread. A linear-phase low-pass FIR (Blackman-windowed
// sinc, unit DC gain) ahead of keeping every factor-th sample, so what lies above the new
// Nyquist frequency does not fold into the spectra: with the default 127 taps at 10 kHz ->
// 5 kHz, flat within 0.1 dB to 2 kHz and below -70 dB from 2.5 kHz on (tested). Only the kept
// outputs are computed.
#include <array>
#include <cstddef>
#include <vector>

namespace ambd::web {

class TelemetryDecimator {
 public:
  /// Channels filtered side by side: displacement, current, force estimate, plant force, per
  /// axis (4 x kMaxAxes), then the loop time and the speed (a symmetric FIR of unit DC gain
  /// gives a ramp's centre value: the time of the output sample, exactly).
  static constexpr std::size_t kChannels = 18;
  using Sample = std::array<double, kChannels>;

  /// The factor that brings input_rate_hz down to the lowest rate >= min_output_rate_hz
  /// (at least 1: no decimation).
  [[nodiscard]] static std::size_t factor_for(double input_rate_hz, double min_output_rate_hz);

  /// factor 1: every sample passes unfiltered. Otherwise taps (odd, >= 3) with the cut-off at
  /// cutoff_fraction of the output Nyquist frequency. Throws std::invalid_argument otherwise.
  TelemetryDecimator(std::size_t factor, std::size_t taps = 127, double cutoff_fraction = 0.9);

  /// One input sample; true when an output is due, then written to out (delayed by
  /// (taps - 1) / 2 input samples, the filter's group delay).
  bool push(const Sample& in, Sample& out);
  /// Forgets the history (after a gap in the input).
  void reset();

  [[nodiscard]] std::size_t factor() const noexcept { return factor_; }
  /// Input samples an output lags its newest input by.
  [[nodiscard]] std::size_t delay_samples() const noexcept { return (taps_.size() - 1) / 2; }

 private:
  std::size_t factor_;
  std::vector<double> taps_;
  std::vector<Sample> history_;  // circular, taps_.size() long
  std::size_t next_ = 0;         // where the next input goes
  std::size_t filled_ = 0;
  std::size_t phase_ = 0;  // inputs since the last output
};

}  // namespace ambd::web
