#pragma once
// On-line identification of each bearing axis's displacement and current stiffness (k_x, k_i)
// while levitated: the values the displacement-stiffness compensation G_cm needs.
//
// Why: G_cm drives the synchronous current to i(j Omega) = -(k_x / k_i) x(j Omega) with the
// DESIGN ratio. With the plant's ratio rho times that, the synchronous force k_x x + k_i i is
// left at (1 - 1/rho) k_x x(j Omega): k_x 20 % off alone caps the 1x force at about 40 dB
// below PID only for paper A at 200 Hz, k_x +20 % with k_i -20 % at about 31 dB. The force is
// not measured, so no loop can correct the ratio by itself; it has to be measured.
//
// Method (closed loop, under the PID): a test current a(t) A sum_j sin(w_j t) is added to the
// command of every axis, at frequencies that are no rotor harmonic. There, with no unbalance
// force, the axis obeys m x'' = k_x x + k_i i, so the phasors of the MEASURED displacement and
// current at w_j satisfy
//     X_j (-m w_j^2 - k_x) = k_i I_j,   i.e.   k_x + k_i h_j = -m w_j^2,   h_j = I_j / X_j,
// whatever the controller does (the relation is the plant's own; the loop only sets how large
// X_j and I_j are). Both signals are sampled at the same instant, so the computation delay and
// the amplifier lag do not enter. h_j is real for this model: two frequencies give k_x and k_i
// from Re h_j (more are solved by least squares), and the phase residual arg(-h_j) measures
// what the model leaves out (sensor lags, eddy currents); it is reported and bounded. m is the
// mass the axis carries (one bearing plane: the rotor's), known from the rotor's design.
//
// Phasors: a Hann-windowed DFT over window_s at exact bins: every test frequency is rounded
// to a whole number of cycles in the window (frequencies_hz() gives the ones used). A Hann
// window's response to an exact-bin tone is zero two bins and more away, so the test tones do
// not leak into each other; everything else (the synchronous response, runout, the loop's slow
// integral mode) leaks through Hann sidelobes that fall 18 dB per octave (-67 dB 10 bins away).
// With white noise sigma on a signal of amplitude A the relative phasor error has standard
// deviation (sigma / A) sqrt(6 / N) per real component, N = window_s / dt_s samples.
//
// Rotor harmonics: the synchronous response and the runout are far larger than the test tones'
// share at their own frequencies, so an estimate whose test frequency lies within 2 bins of
// orders 1 to kCheckedRotorOrders of the rotor speed (its range over the window) is invalid
// (rotor_harmonic_overlap): choose the frequencies for the speed the identification runs at.
//
// Sequence: the amplitude ramps in over settle_s (a raised cosine, so no step excites the loop's
// slow modes) and the loop settles; the DFT runs over window_s; the amplitude ramps out over
// taper_s. Then the estimate is solved (a few flops) and the identifier is done.
//
// Real-time: step() is noexcept, allocation-free, and returns a finite injection.
#include <array>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <string_view>

#include "control/dsp/axes.hpp"

namespace ambd::control {

inline constexpr std::size_t kMaxTestFrequencies = 4;
/// Rotor orders a test frequency must stay 2 window bins away from (paper A: 1, 3, 5 dominate).
inline constexpr int kCheckedRotorOrders = 5;

/// What to inject and how to read it.
struct StiffnessTestSignal {
  std::array<double, kMaxTestFrequencies> frequencies_hz{23.0, 83.0, 0.0, 0.0};
  std::size_t frequency_count = 2;  ///< 2 .. kMaxTestFrequencies
  double amplitude_A = 0.05;        ///< peak of each tone, on every axis
  double settle_s = 0.1;            ///< ramp in and let the loop settle (no DFT)
  double window_s = 0.3;            ///< the DFT window; the frequencies go to its bins
  double taper_s = 0.05;            ///< ramp out after the window
  double max_phase_residual_rad = 10.0 * std::numbers::pi / 180.0;  ///< |arg(-h_j)| above: invalid
};

/// Why the test signal cannot run at dt_s (empty: it can): frequencies below Nyquist/2, at
/// least 2 bins (after rounding) and 2 bins apart, amplitude > 0, times finite and >= 0.
[[nodiscard]] std::string_view stiffness_test_signal_problem(const StiffnessTestSignal& s,
                                                             double dt_s) noexcept;

/// One axis's identified stiffness.
struct StiffnessEstimate {
  bool valid = false;  ///< finite, k_i non-zero, phase residual within the bound, no overlap
  bool rotor_harmonic_overlap = false;  ///< a test frequency near a rotor harmonic (header)
  double k_x_N_m = 0.0;                 ///< displacement stiffness (positive for a biased AMB)
  double k_i_N_A = 0.0;                 ///< current stiffness
  double phase_residual_rad = 0.0;      ///< the largest |arg(-h_j)| over the frequencies
  double min_displacement_m = 0.0;      ///< the smallest test-tone displacement amplitude
  double residual_N_m = 0.0;            ///< rms of k_x + k_i Re h_j + m w_j^2 (0 for 2 frequencies)
};

/// Real-time safe: the least-squares solution of k_x + k_i Re(h_j) = -m w_j^2 over the
/// frequencies, h_j = current / displacement phasor at omega_rad_s[j]. Invalid (valid false)
/// unless at least two frequencies, mass > 0, everything finite and the system well posed.
[[nodiscard]] StiffnessEstimate solve_stiffness(
    double mass_kg, std::span<const double> omega_rad_s,
    std::span<const std::complex<double>> current_per_displacement_A_m,
    double max_phase_residual_rad) noexcept;

class StiffnessIdentifier {
 public:
  /// Throws std::invalid_argument unless dt_s > 0 and mass_kg > 0 (finite).
  StiffnessIdentifier(double dt_s, double mass_kg);

  /// Real-time safe: starts an identification on the first `axes` axes. False (nothing
  /// changed) if the signal is unusable (stiffness_test_signal_problem) or axes > kMaxAxes.
  bool start(const StiffnessTestSignal& signal, std::size_t axes) noexcept;
  /// Real-time safe: stops at once (no estimate); the injection is zero from now on.
  void abort() noexcept;
  /// Real-time safe: one period. Reads the measured displacement and current and the rotor
  /// speed, writes the test current to add to each axis's command (zero when not running).
  /// When the last sample of the taper is taken the estimates are solved and done() becomes
  /// true.
  void step(const AxisArray& displacement_m, const AxisArray& current_A, double speed_hz,
            AxisArray& injection_A) noexcept;

  [[nodiscard]] bool running() const noexcept { return running_; }
  /// True once the last started identification completed (until the next start()).
  [[nodiscard]] bool done() const noexcept { return done_; }
  [[nodiscard]] std::size_t axes() const noexcept { return axes_; }
  [[nodiscard]] const StiffnessEstimate& estimate(std::size_t axis) const noexcept {
    return estimates_[axis];
  }
  /// The frequencies used (the requested ones on the window's bins) and their count.
  [[nodiscard]] std::span<const double> frequencies_hz() const noexcept {
    return {frequencies_hz_.data(), signal_.frequency_count};
  }
  /// The measured h_j = I_j / X_j of one axis [A/m].
  [[nodiscard]] std::complex<double> current_per_displacement(std::size_t axis,
                                                              std::size_t j) const noexcept;
  [[nodiscard]] double mass_kg() const noexcept { return mass_kg_; }
  [[nodiscard]] double dt_s() const noexcept { return dt_s_; }

 private:
  void finish() noexcept;

  double dt_s_;
  double mass_kg_;
  StiffnessTestSignal signal_{};
  std::size_t axes_ = 0;
  bool running_ = false;
  bool done_ = false;
  std::uint64_t k_ = 0;  // samples since start
  std::uint64_t settle_samples_ = 0;
  std::uint64_t window_samples_ = 0;
  std::uint64_t taper_samples_ = 0;
  double min_speed_hz_ = 0.0;  // over the DFT window
  double max_speed_hz_ = 0.0;
  std::array<double, kMaxTestFrequencies> frequencies_hz_{};
  std::array<std::complex<double>, kMaxTestFrequencies> phasor_{};   // e^{j w_j k dt}
  std::array<std::complex<double>, kMaxTestFrequencies> advance_{};  // e^{j w_j dt}
  using Sums = std::array<std::array<std::complex<double>, kMaxTestFrequencies>, kMaxAxes>;
  Sums sum_x_{};
  Sums sum_i_{};
  std::array<StiffnessEstimate, kMaxAxes> estimates_{};
};

}  // namespace ambd::control
