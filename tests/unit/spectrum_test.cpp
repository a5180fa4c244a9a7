#include "control/dsp/spectrum.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "control/dsp/decibel.hpp"

namespace ambd::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kFs = 10'000.0;

struct Tone {
  double frequency_hz;
  double amplitude;
  double phase_rad;
};

/// dc + sum A cos(2 pi f t + phi) + white noise, t = n / fs.
std::vector<double> synth(std::size_t n, double dc, const std::vector<Tone>& tones,
                          double noise_sigma = 0.0, unsigned seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sigma > 0.0 ? noise_sigma : 1.0);
  std::vector<double> x(n, dc);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / kFs;
    for (const Tone& tone : tones) {
      x[k] += tone.amplitude * std::cos(2.0 * kPi * tone.frequency_hz * t + tone.phase_rad);
    }
    if (noise_sigma > 0.0) x[k] += noise(rng);
  }
  return x;
}

/// Continuous-time Hann response to a tone delta bins off the bin read (the limit of the
/// periodic window for large N): sinc(delta) / (1 - delta^2).
double hann_scallop(double delta) {
  if (delta == 0.0) return 1.0;
  return std::sin(kPi * delta) / (kPi * delta) / (1.0 - delta * delta);
}

double wrap_pi(double a) {
  return std::remainder(a, 2.0 * kPi);
}

double to_d(std::size_t n) {
  return static_cast<double>(n);
}

TEST(AmplitudeSpectrum, ToneOnABinReadsItsPeakAmplitudeAndTheMeanIsRemoved) {
  for (const std::size_t n : {1000u, 999u}) {
    const double bin_hz = kFs / static_cast<double>(n);
    const auto x = synth(n, 3.0, {{37 * bin_hz, 0.7, 0.4}});
    const AmplitudeSpectrum s = amplitude_spectrum(x, kFs);
    ASSERT_EQ(s.amplitude.size(), n / 2 + 1);
    EXPECT_NEAR(s.bin_width_hz, bin_hz, 1e-12);
    EXPECT_NEAR(s.frequency_hz[37], 37 * bin_hz, 1e-9);
    EXPECT_NEAR(s.removed_mean, 3.0, 1e-12);
    EXPECT_NEAR(s.amplitude[37], 0.7, 1e-12);
    // The periodic Hann window spreads a bin-centred tone over exactly three bins.
    EXPECT_NEAR(s.amplitude[36], 0.35, 1e-12);
    EXPECT_NEAR(s.amplitude[38], 0.35, 1e-12);
    for (std::size_t k = 0; k < s.amplitude.size(); ++k) {
      if (k < 36 || k > 38) {
        EXPECT_LT(s.amplitude[k], 1e-12) << "bin " << k << " n " << n;
      }
    }
  }
}

TEST(AmplitudeSpectrum, NyquistToneIsNotDoubled) {
  const auto x = synth(64, 0.0, {{kFs / 2, 0.25, 0.0}});
  const AmplitudeSpectrum s = amplitude_spectrum(x, kFs);
  EXPECT_NEAR(s.amplitude.back(), 0.25, 1e-12);
  EXPECT_NEAR(s.frequency_hz.back(), kFs / 2, 1e-9);
}

TEST(AmplitudeSpectrum, ToneBetweenBinsShowsTheHannScallopingLoss) {
  const std::size_t n = 4096;
  const double bin_hz = kFs / n;
  for (const double delta : {0.5, 0.25, 0.1}) {
    const auto x = synth(n, 0.0, {{(100.0 + delta) * bin_hz, 1.0, 1.0}});
    const AmplitudeSpectrum s = amplitude_spectrum(x, kFs);
    // The periodic window approaches the continuous response as 1/N^2.
    EXPECT_NEAR(db(s.amplitude[100]), db(hann_scallop(delta)), 1e-4) << delta;
    EXPECT_NEAR(db(s.amplitude[101]), db(hann_scallop(1.0 - delta)), 1e-4) << delta;
  }
  // Worst case, half-way: 8 / (3 pi) = -1.42 dB.
  EXPECT_NEAR(db(hann_scallop(0.5)), -1.4236, 1e-4);
}

TEST(AmplitudeSpectrum, ParsevalHoldsForTheScaledBins) {
  const std::size_t n = 1536;  // even, not a power of two
  const auto x = synth(n, -0.2, {{123.4, 0.3, 0.1}, {2222.2, 0.05, 2.0}}, 0.01, 7);
  const AmplitudeSpectrum s = amplitude_spectrum(x, kFs);
  // Energy of the windowed, mean-removed record, computed here in the time domain.
  double energy = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double w = 0.5 - 0.5 * std::cos(2.0 * kPi * to_d(k) / to_d(n));
    energy += std::pow(w * (x[k] - s.removed_mean), 2);
  }
  double spectral = 0.0;
  for (std::size_t k = 0; k < s.amplitude.size(); ++k) {
    const bool unpaired = k == 0 || 2 * k == n;
    spectral += unpaired ? std::pow(s.amplitude[k], 2) : std::pow(s.amplitude[k], 2) / 2.0;
  }
  const double window_sum = to_d(n) / 2.0;
  EXPECT_NEAR(spectral, to_d(n) * energy / (window_sum * window_sum), 1e-12 * spectral);
}

TEST(AmplitudeSpectrum, WhiteNoisePowerIsTheHannNoiseBandwidthTimesTheVariance) {
  const std::size_t n = 65536;
  const double sigma = 0.3;
  const auto x = synth(n, 1.0, {}, sigma, 11);
  const AmplitudeSpectrum s = amplitude_spectrum(x, kFs);
  double half_power = 0.0;
  for (const double a : s.amplitude) half_power += a * a / 2.0;
  // ENBW of Hann = 1.5 bins; the relative spread of this estimate is ~2/sqrt(N) = 0.8 %.
  EXPECT_NEAR(half_power / (1.5 * sigma * sigma), 1.0, 0.03);
}

TEST(AmplitudeSpectrum, RejectsABadSampleRateAndShortRecords) {
  const std::vector<double> x(16, 1.0);
  EXPECT_THROW((void)amplitude_spectrum(x, 0.0), std::invalid_argument);
  EXPECT_THROW((void)amplitude_spectrum(x, std::nan("")), std::invalid_argument);
  EXPECT_TRUE(amplitude_spectrum(std::span<const double>(x).first(1), kFs).amplitude.empty());
}

// The paper's current harmonics at 200 Hz, -14.8 / -28.6 / -33.3 dB re 1 A.
const std::vector<int> kOrders = {1, 3, 5};
const std::array<double, 3> kAmplitudes = {0.182, 0.037, 0.0216};
const std::array<double, 3> kPhases = {0.3, -2.0, 2.9};

std::vector<Tone> rotor_tones(double rotor_hz) {
  std::vector<Tone> tones;
  for (std::size_t i = 0; i < kOrders.size(); ++i) {
    tones.push_back({kOrders[i] * rotor_hz, kAmplitudes[i], kPhases[i]});
  }
  return tones;
}

/// Runs harmonics() on a synthetic record; returns the worst amplitude error [dB] and checks
/// the phases (referred to the first analysed sample).
double worst_harmonic_error_db(double rotor_hz, std::size_t n, double noise_sigma,
                               double phase_tolerance_rad) {
  const auto x = synth(n, 0.5, rotor_tones(rotor_hz), noise_sigma, static_cast<unsigned>(n));
  const HarmonicAmplitudes h = harmonics(x, kFs, rotor_hz, kOrders);
  EXPECT_EQ(h.status, HarmonicStatus::kOk);
  EXPECT_EQ(h.components.size(), kOrders.size());
  if (h.status != HarmonicStatus::kOk) return INFINITY;
  const double samples_per_rev = kFs / rotor_hz;
  // These short records are all fast FFT lengths: every whole revolution is used.
  EXPECT_EQ(h.revolutions, static_cast<std::size_t>(std::floor(to_d(n) / samples_per_rev + 1e-9)));
  EXPECT_LE(h.samples_used, n);
  EXPECT_LT(std::abs(to_d(h.samples_used) - to_d(h.revolutions) * samples_per_rev), 1.0);
  const double t0 = static_cast<double>(n - h.samples_used) / kFs;
  double worst = 0.0;
  for (std::size_t i = 0; i < kOrders.size(); ++i) {
    const HarmonicComponent& c = h.components[i];
    EXPECT_EQ(c.order, kOrders[i]);
    EXPECT_DOUBLE_EQ(c.frequency_hz, kOrders[i] * rotor_hz);
    // Residual bin offset left by rounding the window to whole samples.
    EXPECT_LT(std::abs(c.bin_offset), kOrders[i] * rotor_hz / kFs);
    worst = std::max(worst, std::abs(db(c.amplitude) - db(kAmplitudes[i])));
    const double expected_phase = kPhases[i] + 2.0 * kPi * c.frequency_hz * t0;
    EXPECT_NEAR(wrap_pi(c.phase_rad - expected_phase), 0.0, phase_tolerance_rad)
        << rotor_hz << " Hz, n " << n << ", order " << c.order;
  }
  return worst;
}

// 200 Hz: 50 samples/rev; 230 Hz: 43.48 (not whole); 250 Hz: 40. Lengths include the
// shortest accepted record (4 revolutions) and lengths that are not whole revolutions.
constexpr std::array<double, 3> kSpeeds = {200.0, 230.0, 250.0};
constexpr std::array<std::size_t, 7> kLengths = {174, 200, 500, 1000, 1234, 2048, 5000};

TEST(Harmonics, NoisyRecordReadsEveryHarmonicWithinATenthOfADecibel) {
  double worst = 0.0;
  for (const double rotor_hz : kSpeeds) {
    for (const std::size_t n : kLengths) {
      if (to_d(n) < 4 * kFs / rotor_hz) continue;
      // Noise 2e-4 rms: 40 dB under the 5x line, ~0.01 dB spread on it at 4 revolutions.
      const double e = worst_harmonic_error_db(rotor_hz, n, 2e-4, 0.02);
      EXPECT_LT(e, 0.1) << rotor_hz << " Hz, n = " << n;
      worst = std::max(worst, e);
    }
  }
  std::printf("[harmonics] noisy records: worst amplitude error %.4f dB\n", worst);
}

TEST(Harmonics, CleanRecordIsExactWhateverTheSamplesPerRevolution) {
  double worst = 0.0;
  for (const double rotor_hz : {200.0, 230.0, 250.0, 217.3, 401.7}) {
    for (const std::size_t n : kLengths) {
      if (to_d(n) < 4 * kFs / rotor_hz) continue;
      // What is left is Hann-sidelobe leakage between the lines, largest at 4 revolutions.
      const double e = worst_harmonic_error_db(rotor_hz, n, 0.0, 1e-4);
      EXPECT_LT(e, 1e-3) << rotor_hz << " Hz, n = " << n;
      worst = std::max(worst, e);
    }
  }
  std::printf("[harmonics] clean records: worst amplitude error %.2e dB\n", worst);
}

TEST(Harmonics, ResidualScallopingOfTheRawBinIsWhatTheOffsetPredicts) {
  // 230 Hz: the trimmed window is a whole number of revolutions only to within one sample,
  // so the raw FFT bin reads low by the Hann response at bin_offset; harmonics() divides
  // that out. Here the raw bin of amplitude_spectrum() on the same window shows it.
  const double rotor_hz = 230.0;
  const auto x = synth(1990, 0.5, rotor_tones(rotor_hz));
  const HarmonicAmplitudes h = harmonics(x, kFs, rotor_hz, kOrders);
  ASSERT_EQ(h.status, HarmonicStatus::kOk);
  EXPECT_EQ(h.revolutions, 45u);
  EXPECT_EQ(h.samples_used, 1957u);  // 45 * 43.478 = 1956.5 -> 1957
  const AmplitudeSpectrum raw =
      amplitude_spectrum(std::span<const double>(x).last(h.samples_used), kFs);
  double worst_raw_loss_db = 0.0;
  for (std::size_t i = 0; i < kOrders.size(); ++i) {
    const HarmonicComponent& c = h.components[i];
    EXPECT_GT(std::abs(c.bin_offset), 1e-3);  // not on a bin: the test exercises something
    const std::size_t bin = static_cast<std::size_t>(kOrders[i]) * h.revolutions;
    const double raw_loss_db = db(raw.amplitude[bin]) - db(kAmplitudes[i]);
    EXPECT_NEAR(raw_loss_db, db(hann_scallop(c.bin_offset)), 2e-4) << c.order;
    worst_raw_loss_db = std::min(worst_raw_loss_db, raw_loss_db);
    EXPECT_NEAR(db(c.amplitude), db(kAmplitudes[i]), 1e-4);
  }
  std::printf("[harmonics] 230 Hz, 45 rev: raw-bin scalloping up to %.4f dB, removed\n",
              worst_raw_loss_db);
}

std::size_t largest_prime_factor(std::size_t n) {
  std::size_t largest = 1;
  for (std::size_t p = 2; p * p <= n; ++p) {
    for (; n % p == 0; n /= p) largest = p;
  }
  return n > 1 ? n : largest;
}

TEST(Harmonics, AvoidsPrimeFftLengthsAndStaysExact) {
  // 460 revolutions at 230.0345 Hz are exactly 19 997 samples, a prime: kissfft would take
  // about a second. The window drops a few revolutions for a smooth length instead.
  const std::size_t n = 19997;
  ASSERT_EQ(largest_prime_factor(n), n);
  const double rotor_hz = kFs * 460.0 / to_d(n);
  const auto x = synth(n, 0.5, rotor_tones(rotor_hz), 0.0);
  const HarmonicAmplitudes h = harmonics(x, kFs, rotor_hz, kOrders);
  ASSERT_EQ(h.status, HarmonicStatus::kOk);
  EXPECT_LT(h.revolutions, 460u);
  EXPECT_GE(h.revolutions, 414u);  // never below 90 %
  const std::size_t factor = largest_prime_factor(h.samples_used);
  EXPECT_TRUE(factor <= 61 || h.samples_used * factor <= (1u << 22)) << factor;
  EXPECT_LT(std::abs(to_d(h.samples_used) - to_d(h.revolutions) * kFs / rotor_hz), 1.0);
  for (std::size_t i = 0; i < kOrders.size(); ++i) {
    EXPECT_NEAR(db(h.components[i].amplitude), db(kAmplitudes[i]), 1e-4) << kOrders[i];
  }
  std::printf("[harmonics] prime record of %zu: %zu rev, %zu samples (largest factor %zu)\n", n,
              h.revolutions, h.samples_used, factor);
}

TEST(Harmonics, RejectsRecordsShorterThanFourRevolutions) {
  const auto x = synth(200, 0.0, rotor_tones(200.0));  // exactly 4 revolutions at 200 Hz
  EXPECT_EQ(harmonics(x, kFs, 200.0, kOrders).status, HarmonicStatus::kOk);
  const HarmonicAmplitudes short_record =
      harmonics(std::span<const double>(x).first(199), kFs, 200.0, kOrders);
  EXPECT_EQ(short_record.status, HarmonicStatus::kTooFewRevolutions);
  ASSERT_EQ(short_record.components.size(), 3u);
  for (const HarmonicComponent& c : short_record.components) {
    EXPECT_TRUE(std::isnan(c.amplitude));
    EXPECT_TRUE(std::isnan(c.phase_rad));
  }
  EXPECT_EQ(harmonics({}, kFs, 200.0, kOrders).status, HarmonicStatus::kTooFewRevolutions);
}

TEST(Harmonics, BadInputsGiveAStatusAndNaNNotAnException) {
  auto x = synth(1000, 0.0, rotor_tones(200.0));
  EXPECT_EQ(harmonics(x, kFs, 0.0, kOrders).status, HarmonicStatus::kInvalidInput);
  EXPECT_EQ(harmonics(x, kFs, -200.0, kOrders).status, HarmonicStatus::kInvalidInput);
  EXPECT_EQ(harmonics(x, -kFs, 200.0, kOrders).status, HarmonicStatus::kInvalidInput);
  EXPECT_EQ(harmonics(x, kFs, std::nan(""), kOrders).status, HarmonicStatus::kInvalidInput);
  x[500] = std::nan("");
  const HarmonicAmplitudes h = harmonics(x, kFs, 200.0, kOrders);
  EXPECT_EQ(h.status, HarmonicStatus::kInvalidInput);
  EXPECT_TRUE(std::isnan(h.components[0].amplitude));
}

TEST(Harmonics, OrdersThatCannotBeMeasuredAreNaNOnTheirOwn) {
  const auto x = synth(1000, 0.0, rotor_tones(230.0));
  const std::vector<int> orders = {0, -1, 3, 22, 25};  // 22 x 230 = 5060 Hz > Nyquist
  const HarmonicAmplitudes h = harmonics(x, kFs, 230.0, orders);
  ASSERT_EQ(h.status, HarmonicStatus::kOk);
  EXPECT_TRUE(std::isnan(h.components[0].amplitude));
  EXPECT_TRUE(std::isnan(h.components[1].amplitude));
  EXPECT_NEAR(db(h.components[2].amplitude), db(kAmplitudes[1]), 1e-4);
  EXPECT_TRUE(std::isnan(h.components[3].amplitude));
  EXPECT_TRUE(std::isnan(h.components[4].amplitude));
}

/// Harmonic of a rotor whose speed ramps linearly by `relative_change` over the record,
/// read with the mean speed.
double ramp_loss_db(int order, double mean_hz, double relative_change, std::size_t n,
                    std::size_t* revolutions) {
  const double duration_s = static_cast<double>(n) / kFs;
  const double rate = relative_change * mean_hz / duration_s;  // [Hz/s]
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / kFs - duration_s / 2;  // centred on the mean
    x[k] = std::cos(2.0 * kPi * order * (mean_hz * t + 0.5 * rate * t * t));
  }
  const std::vector<int> orders = {order};
  const HarmonicAmplitudes h = harmonics(x, kFs, mean_hz, orders);
  *revolutions = h.revolutions;
  return db(h.components[0].amplitude);
}

TEST(Harmonics, SpeedDriftDuringTheWindowCostsWhatTheHeaderSays) {
  // 200 Hz, 2000 samples = 40 revolutions, so the window is the whole record and its mean
  // speed is the one passed. A linear ramp sweeps harmonic k over s = k n_rev r bins; with
  // the window centred on t = 0 (length 1) the harmonic's phase error is pi s t^2, and for
  // small s the Hann-weighted reading is |<exp(j pi s t^2)>| = sqrt(1 - (pi s)^2 var(t^2)),
  // var(t^2) = <t^4> - <t^2>^2 under the weight cos^2(pi t), in closed form:
  const double pi2 = kPi * kPi;
  const double mean_t2 = 1.0 / 12.0 - 1.0 / (2.0 * pi2);
  const double mean_t4 = 1.0 / 80.0 - 1.0 / (4.0 * pi2) + 1.5 / (pi2 * pi2);
  const double var_t2 = mean_t4 - mean_t2 * mean_t2;
  double worst = 0.0;
  for (const double sweep_bins : {0.25, 0.5, 1.0}) {
    std::size_t revs = 0;
    const double loss = ramp_loss_db(5, 200.0, sweep_bins / (5 * 40), 2000, &revs);
    ASSERT_EQ(revs, 40u);
    const double predicted = 10.0 * std::log10(1.0 - pi2 * sweep_bins * sweep_bins * var_t2);
    // The O(s^4) terms left out reach 1 % of the loss at s = 1.
    EXPECT_NEAR(loss, predicted, 0.02 * std::abs(predicted)) << sweep_bins;
    worst = std::min(worst, loss);
  }
  std::printf("[harmonics] linear speed ramp over 1 bin: %.4f dB (~0.064 s^2 dB)\n", worst);
  std::size_t revs = 0;
  const double two_bins = ramp_loss_db(5, 200.0, 2.0 / (5 * 40), 2000, &revs);
  EXPECT_LT(two_bins, -0.2);
  EXPECT_GT(two_bins, -0.3);
}

}  // namespace
}  // namespace ambd::control
