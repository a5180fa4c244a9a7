#pragma once
// Amplitude spectra and rotor-harmonic levels of a recorded window (analysis-time: these
// allocate; run them off the control loop). The FFT is Eigen's unsupported FFT module with
// its default kissfft backend; harmonics() evaluates the DFT only at the bins it reads.
#include <cstddef>
#include <span>
#include <vector>

namespace ambd::control {

/// Single-sided amplitude spectrum of one record.
struct AmplitudeSpectrum {
  std::vector<double> frequency_hz;  ///< bin k sits at k * bin_width_hz, k = 0 .. N/2
  std::vector<double> amplitude;     ///< single-sided peak amplitude, in the signal's unit
  double bin_width_hz = 0.0;         ///< sample_rate_hz / N
  double removed_mean = 0.0;         ///< mean of the record, subtracted before windowing
};

/// Hann-windowed amplitude spectrum of the whole record (N samples, any N >= 2).
///
/// The record's mean is subtracted first (reported in removed_mean), so a DC offset does not
/// leak into the lowest bins through the window; bin 0 then holds only what is left of the
/// slope of the record. The window is the periodic ("DFT-even") Hann window, whose coherent
/// gain is exactly 0.5; the scaling 2 |X_k| / sum(w) (|X_k| / sum(w) for DC and, N even, the
/// Nyquist bin) makes a sinusoid A cos(2 pi f t + phi) with f on a bin read exactly A. A tone
/// between bins reads low by the Hann scalloping loss, at most 1.42 dB half-way between bins.
/// For white noise the expected sum(amplitude^2 / 2) over the bins is 1.5 (the Hann equivalent
/// noise bandwidth in bins) times its variance; for any record, Parseval holds exactly for the
/// windowed samples (tested).
/// Cost: kissfft takes about N times N's largest prime factor; pick smooth lengths (a power
/// of two, 2^a 3^b 5^c): 20 000 samples take 1 ms, the prime 19 997 over a second.
/// Fewer than 2 samples give an empty spectrum. Throws std::invalid_argument unless
/// sample_rate_hz is positive and finite.
[[nodiscard]] AmplitudeSpectrum amplitude_spectrum(std::span<const double> signal,
                                                   double sample_rate_hz);

/// Fewest whole revolutions harmonics() accepts. With n_rev revolutions, neighbouring orders
/// (and order 1 and DC) are n_rev bins apart; from 4 on, their Hann main lobes (+-2 bins) do
/// not overlap.
inline constexpr std::size_t kMinHarmonicRevolutions = 4;

enum class HarmonicStatus {
  kOk,
  kTooFewRevolutions,  ///< the record spans fewer than kMinHarmonicRevolutions revolutions
  kInvalidInput,       ///< sample rate or rotor speed not positive and finite, or a NaN/inf sample
};

/// One rotor harmonic: signal part A cos(2 pi order rotor_hz t + phase), t = 0 at the first
/// analysed sample.
struct HarmonicComponent {
  int order = 0;
  double frequency_hz = 0.0;  ///< order * rotor_hz
  double amplitude = 0.0;     ///< single-sided peak amplitude, signal unit; NaN if unmeasured
  double phase_rad = 0.0;     ///< phase of the cosine at the first analysed sample; NaN likewise
  double bin_offset = 0.0;    ///< exact bin position of the harmonic minus the bin read; NaN too
};

struct HarmonicAmplitudes {
  HarmonicStatus status = HarmonicStatus::kInvalidInput;
  std::vector<HarmonicComponent> components;  ///< one per requested order, in request order
  std::size_t revolutions = 0;                ///< whole revolutions in the analysed window
  std::size_t samples_used = 0;  ///< the analysed window: the LAST samples_used samples
};

/// Peak amplitude and phase of the rotor harmonics `orders` (1 = synchronous) in a record.
///
/// The window is the most recent n_rev whole revolutions, M samples with |M - n_rev
/// sample_rate_hz / rotor_hz| < 1, so harmonic k falls on FFT bin k n_rev up to the rounding
/// of M: it sits |bin_offset| < k rotor_hz / sample_rate_hz bins off (230 Hz at 10 kHz, 43.48
/// samples per revolution: < 0.023 k bins, a Hann scalloping loss below 0.003 k^2 dB). That
/// residual is removed: the bin is divided by the window's exact response at that offset, so
/// a steady sinusoid reads its amplitude and phase whatever the samples per revolution. What
/// is left is leakage from the other harmonics and from the negative-frequency image through
/// the Hann sidelobes: at most 3e-4 dB with 4 revolutions and orders 1/3/5 (spectrum_test.cpp).
/// The mean of the window is removed before windowing (harmonics are unaffected).
///
/// n_rev is the largest whole number of revolutions in the record for which M is a fast FFT
/// length for kissfft, whose cost grows with M times M's largest prime factor (a prime M of
/// 19 997 takes over a second, a 61-smooth one milliseconds): M has no prime factor above 61,
/// or M times that factor is below 2^22 (so short windows always get every revolution). The
/// search gives up at 90 % of the revolutions the record holds and takes the smoothest
/// length seen; fewer revolutions only widen the bins, they do not bias the reading. (The
/// bins are now read by a direct DFT, O(M) per order, which does not need a smooth M; the
/// rule stays so that the analysed window, and with it every reported level, is unchanged
/// and matches amplitude_spectrum() of the same samples.)
///
/// Cost: one pass over the window per order, plus a twiddle table of M entries computed
/// once per thread for each new M (consecutive calls with one M share it).
///
/// Speed: rotor_hz is the caller's MEAN speed over the window. If the speed drifted by a
/// fraction r during it, harmonic k sweeps over s = k n_rev r bins and reads low: a linear
/// ramp costs about 0.064 s^2 dB (s = 1: 0.06 dB, 2: 0.25 dB, 4: 1 dB; see the test). Keep
/// s below ~1.2 for 0.1 dB: shorten the window, or resample in the angle domain.
///
/// Never throws for data or speed (only std::bad_alloc): a bad sample rate, a stopped rotor
/// (rotor_hz <= 0) or a NaN sample give kInvalidInput, a record shorter than
/// kMinHarmonicRevolutions revolutions gives kTooFewRevolutions; then every amplitude and
/// phase is NaN. An order <= 0, or at or above the Nyquist frequency, gets NaN on its own.
[[nodiscard]] HarmonicAmplitudes harmonics(std::span<const double> signal, double sample_rate_hz,
                                           double rotor_hz, std::span<const int> orders);

}  // namespace ambd::control
