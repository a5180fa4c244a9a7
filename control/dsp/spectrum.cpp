#include "control/dsp/spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <unsupported/Eigen/FFT>

namespace ambd::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Periodic Hann window of length n: w[k] = 0.5 - 0.5 cos(2 pi k / n). Its sum is exactly
/// n / 2, and a tone on a bin leaks only into the two neighbouring bins.
std::vector<double> hann_window(std::size_t n) {
  std::vector<double> w(n);
  const double step = 2.0 * std::numbers::pi / static_cast<double>(n);
  for (std::size_t k = 0; k < n; ++k) w[k] = 0.5 - 0.5 * std::cos(step * static_cast<double>(k));
  return w;
}

double mean_of(std::span<const double> x) {
  double sum = 0.0;
  for (const double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

/// Half spectrum X_0 .. X_{n/2} of the windowed, mean-removed record.
std::vector<std::complex<double>> windowed_half_spectrum(std::span<const double> x,
                                                         const std::vector<double>& window,
                                                         double mean) {
  std::vector<double> y(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) y[k] = window[k] * (x[k] - mean);
  Eigen::FFT<double> fft;
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<std::complex<double>> spectrum;
  fft.fwd(spectrum, y);
  return spectrum;
}

/// D(x) = sum_{n<n_total} e^{+j 2 pi x n / n_total} in closed form (the Dirichlet kernel),
/// for |x| < n_total: e^{j pi x (n_total - 1) / n_total} sin(pi x) / sin(pi x / n_total).
std::complex<double> dirichlet(double x, std::size_t n_total) {
  const double n = static_cast<double>(n_total);
  if (x == 0.0) return n;
  const double magnitude = std::sin(std::numbers::pi * x) / std::sin(std::numbers::pi * x / n);
  return std::polar(magnitude, std::numbers::pi * x * (n - 1.0) / n);
}

/// The periodic Hann window's response sum_n w[n] e^{+j 2 pi delta n / n_total} to a tone
/// delta bins above the bin read: X_b = (A/2) e^{j phi} * this, plus leakage from elsewhere.
/// With w[n] = 1/2 - (e^{j 2 pi n / N} + e^{-j 2 pi n / N}) / 4 it is three Dirichlet kernels
/// (O(1) instead of a sum over the window; |delta| <= 1/2, so no kernel is at its pole).
std::complex<double> window_response(std::size_t n_total, double delta) {
  return 0.5 * dirichlet(delta, n_total) -
         0.25 * (dirichlet(delta + 1.0, n_total) + dirichlet(delta - 1.0, n_total));
}

/// e^{-j 2 pi m / n}, m = 0 .. n - 1: the DFT's twiddle factors, which also give the periodic
/// Hann window (w[m] = (1 - Re) / 2). Cached per thread for the last length: a report reads
/// every signal of a window at one length, so the table is computed once per window.
const std::vector<std::complex<double>>& twiddles(std::size_t n) {
  thread_local std::vector<std::complex<double>> table;
  if (table.size() != n) {
    table.resize(n);
    const double step = -2.0 * std::numbers::pi / static_cast<double>(n);
    for (std::size_t m = 0; m < n; ++m) table[m] = std::polar(1.0, step * static_cast<double>(m));
  }
  return table;
}

bool positive_finite(double v) {
  return std::isfinite(v) && v > 0.0;
}

std::size_t largest_prime_factor(std::size_t n) {
  std::size_t largest = 1;
  for (std::size_t p = 2; p * p <= n; ++p) {
    while (n % p == 0) {
      largest = p;
      n /= p;
    }
  }
  return n > 1 ? n : largest;
}

/// kissfft costs about n * (largest prime factor of n) operations: a prime length of 20 000
/// takes a second, a 61-smooth one a few milliseconds.
bool fft_length_is_fast(std::size_t n) {
  const std::size_t p = largest_prime_factor(n);
  return p <= 61 || n * p <= (std::size_t{1} << 22);
}

struct AnalysisWindow {
  std::size_t revolutions = 0;
  std::size_t samples = 0;
};

/// The most whole revolutions (at least kMinHarmonicRevolutions) whose length, rounded to a
/// whole sample either way (nearest first), is a fast FFT length; searched down to 90 % of the
/// most the record holds, else the candidate with the smallest largest prime factor.
AnalysisWindow choose_window(std::size_t available, double samples_per_rev) {
  // The small allowance keeps a record of exactly n revolutions from rounding down to n - 1.
  const double most = std::floor(static_cast<double>(available) / samples_per_rev + 1e-9);
  if (!(most >= static_cast<double>(kMinHarmonicRevolutions))) return {};
  const auto n_max = static_cast<std::size_t>(most);
  const std::size_t n_min = std::max(kMinHarmonicRevolutions, n_max - n_max / 10);
  AnalysisWindow best;
  std::size_t best_factor = 0;
  for (std::size_t n = n_max; n >= n_min; --n) {
    const double exact = static_cast<double>(n) * samples_per_rev;
    const double nearest = std::round(exact);
    const double other = nearest >= exact ? std::floor(exact) : std::ceil(exact);
    for (const double length : {nearest, other}) {
      const auto m = static_cast<std::size_t>(length);
      if (m > available || m < 2) continue;
      if (fft_length_is_fast(m)) return {n, m};
      const std::size_t factor = largest_prime_factor(m);
      if (best.samples == 0 || factor < best_factor) {
        best = {n, m};
        best_factor = factor;
      }
    }
  }
  return best;
}

}  // namespace

AmplitudeSpectrum amplitude_spectrum(std::span<const double> signal, double sample_rate_hz) {
  if (!positive_finite(sample_rate_hz)) {
    throw std::invalid_argument("amplitude_spectrum: sample rate must be positive and finite");
  }
  AmplitudeSpectrum out;
  const std::size_t n = signal.size();
  if (n < 2) return out;

  const std::vector<double> window = hann_window(n);
  out.removed_mean = mean_of(signal);
  const std::vector<std::complex<double>> spectrum =
      windowed_half_spectrum(signal, window, out.removed_mean);

  const double window_sum = 0.5 * static_cast<double>(n);  // exact for the periodic Hann
  out.bin_width_hz = sample_rate_hz / static_cast<double>(n);
  out.frequency_hz.resize(spectrum.size());
  out.amplitude.resize(spectrum.size());
  for (std::size_t k = 0; k < spectrum.size(); ++k) {
    // DC and (n even) Nyquist have no mirror bin to fold in.
    const bool unpaired = k == 0 || 2 * k == n;
    out.frequency_hz[k] = static_cast<double>(k) * out.bin_width_hz;
    out.amplitude[k] = (unpaired ? 1.0 : 2.0) * std::abs(spectrum[k]) / window_sum;
  }
  return out;
}

HarmonicAmplitudes harmonics(std::span<const double> signal, double sample_rate_hz, double rotor_hz,
                             std::span<const int> orders) {
  HarmonicAmplitudes out;
  out.components.resize(orders.size());
  for (std::size_t i = 0; i < orders.size(); ++i) {
    out.components[i] = {orders[i], orders[i] * rotor_hz, kNaN, kNaN, kNaN};
  }

  bool finite_samples = true;
  for (const double v : signal) finite_samples = finite_samples && std::isfinite(v);
  if (!positive_finite(sample_rate_hz) || !positive_finite(rotor_hz) || !finite_samples) {
    out.status = HarmonicStatus::kInvalidInput;
    return out;
  }

  const AnalysisWindow chosen = choose_window(signal.size(), sample_rate_hz / rotor_hz);
  if (chosen.revolutions == 0) {
    out.status = HarmonicStatus::kTooFewRevolutions;
    return out;
  }
  const std::size_t used = chosen.samples;
  out.status = HarmonicStatus::kOk;
  out.revolutions = chosen.revolutions;
  out.samples_used = used;

  // Only a few bins are read: the DFT at those bins directly, O(used) each, is cheaper than
  // the whole FFT and does not depend on the length's prime factors.
  const std::span<const double> window_samples = signal.last(used);
  const std::vector<std::complex<double>>& twiddle = twiddles(used);
  const double mean = mean_of(window_samples);
  std::vector<double> windowed(used);
  for (std::size_t n = 0; n < used; ++n) {
    windowed[n] = 0.5 * (1.0 - twiddle[n].real()) * (window_samples[n] - mean);
  }

  for (HarmonicComponent& c : out.components) {
    if (c.order <= 0 || !(c.frequency_hz < 0.5 * sample_rate_hz)) continue;
    const double exact_bin = c.frequency_hz / sample_rate_hz * static_cast<double>(used);
    const double bin = std::round(exact_bin);
    const auto b = static_cast<std::size_t>(bin);
    if (2 * b >= used) continue;  // the Nyquist bin has no single-sided reading
    c.bin_offset = exact_bin - bin;
    double re = 0.0;
    double im = 0.0;
    std::size_t index = 0;  // b n mod used
    for (std::size_t n = 0; n < used; ++n) {
      re += windowed[n] * twiddle[index].real();
      im += windowed[n] * twiddle[index].imag();
      index += b;
      index = index >= used ? index - used : index;
    }
    const std::complex<double> line =
        2.0 * std::complex<double>(re, im) / window_response(used, c.bin_offset);
    c.amplitude = std::abs(line);
    c.phase_rad = std::arg(line);
  }
  return out;
}

}  // namespace ambd::control
