#include "control/controllers/stiffness_identification.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ambd::control {
namespace {

constexpr double kMaxTime_s = 60.0;

std::uint64_t samples(double t_s, double dt_s) noexcept {
  return static_cast<std::uint64_t>(std::llround(t_s / dt_s));
}

// The bin (whole cycles in the window) a requested frequency goes to.
long bin_of(double frequency_hz, std::uint64_t window_samples, double dt_s) noexcept {
  return std::lround(frequency_hz * static_cast<double>(window_samples) * dt_s);
}

}  // namespace

std::string_view stiffness_test_signal_problem(const StiffnessTestSignal& s, double dt_s) noexcept {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) return "dt_s must be finite and > 0";
  if (s.frequency_count < 2 || s.frequency_count > kMaxTestFrequencies) {
    return "needs 2 to 4 test frequencies";
  }
  if (!(std::isfinite(s.amplitude_A) && s.amplitude_A > 0.0 && s.amplitude_A <= 10.0)) {
    return "amplitude_A must be in (0, 10]";
  }
  if (!(std::isfinite(s.settle_s) && s.settle_s >= 0.0 && s.settle_s <= kMaxTime_s) ||
      !(std::isfinite(s.taper_s) && s.taper_s >= 0.0 && s.taper_s <= kMaxTime_s)) {
    return "settle_s and taper_s must be in [0, 60]";
  }
  if (!(std::isfinite(s.window_s) && s.window_s > 0.0 && s.window_s <= kMaxTime_s)) {
    return "window_s must be in (0, 60]";
  }
  if (!(std::isfinite(s.max_phase_residual_rad) && s.max_phase_residual_rad > 0.0 &&
        s.max_phase_residual_rad <= std::numbers::pi)) {
    return "max_phase_residual must be in (0, 180] deg";
  }
  const std::uint64_t n = samples(s.window_s, dt_s);
  if (n < 16) return "window_s must hold at least 16 samples";
  const double nyquist_hz = 0.5 / dt_s;
  for (std::size_t j = 0; j < s.frequency_count; ++j) {
    const double f = s.frequencies_hz[j];
    if (!(std::isfinite(f) && f > 0.0 && f < 0.5 * nyquist_hz)) {
      return "test frequencies must be in (0, Nyquist / 2)";
    }
    const long b = bin_of(f, n, dt_s);
    if (b < 2) return "a test frequency is below 2 bins of the window (lengthen window_s)";
    for (std::size_t i = 0; i < j; ++i) {
      if (std::abs(b - bin_of(s.frequencies_hz[i], n, dt_s)) < 2) {
        return "test frequencies must be 2 window bins apart (2 / window_s)";
      }
    }
  }
  return {};
}

StiffnessEstimate solve_stiffness(
    double mass_kg, std::span<const double> omega_rad_s,
    std::span<const std::complex<double>> current_per_displacement_A_m,
    double max_phase_residual_rad) noexcept {
  StiffnessEstimate e;
  const std::size_t count = omega_rad_s.size();
  if (count < 2 || count != current_per_displacement_A_m.size() ||
      !(std::isfinite(mass_kg) && mass_kg > 0.0)) {
    return e;
  }
  // Normal equations of [1 r_j] [k_x k_i]^T = b_j, r_j = Re h_j, b_j = -m w_j^2.
  double sr = 0.0, srr = 0.0, sb = 0.0, srb = 0.0;
  for (std::size_t j = 0; j < count; ++j) {
    const double r = current_per_displacement_A_m[j].real();
    const double b = -mass_kg * omega_rad_s[j] * omega_rad_s[j];
    sr += r;
    srr += r * r;
    sb += b;
    srb += r * b;
    const double phase = std::abs(std::arg(-current_per_displacement_A_m[j]));
    e.phase_residual_rad = std::max(e.phase_residual_rad, std::isfinite(phase) ? phase : 1e9);
  }
  const double n = static_cast<double>(count);
  const double det = n * srr - sr * sr;
  if (!(std::isfinite(det) && det > 1e-12 * n * srr)) return e;
  e.k_i_N_A = (n * srb - sr * sb) / det;
  e.k_x_N_m = (sb - e.k_i_N_A * sr) / n;
  double square_sum = 0.0;
  for (std::size_t j = 0; j < count; ++j) {
    const double r = current_per_displacement_A_m[j].real();
    const double misfit = e.k_x_N_m + e.k_i_N_A * r + mass_kg * omega_rad_s[j] * omega_rad_s[j];
    square_sum += misfit * misfit;
  }
  e.residual_N_m = std::sqrt(square_sum / n);
  e.valid = std::isfinite(e.k_x_N_m) && std::isfinite(e.k_i_N_A) && e.k_i_N_A != 0.0 &&
            std::isfinite(e.residual_N_m) && e.phase_residual_rad <= max_phase_residual_rad;
  return e;
}

StiffnessIdentifier::StiffnessIdentifier(double dt_s, double mass_kg)
    : dt_s_(dt_s), mass_kg_(mass_kg) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw std::invalid_argument("StiffnessIdentifier: dt_s must be finite and > 0");
  }
  if (!(std::isfinite(mass_kg) && mass_kg > 0.0)) {
    throw std::invalid_argument("StiffnessIdentifier: mass_kg must be finite and > 0");
  }
}

bool StiffnessIdentifier::start(const StiffnessTestSignal& signal, std::size_t axes) noexcept {
  if (axes == 0 || axes > kMaxAxes || !stiffness_test_signal_problem(signal, dt_s_).empty()) {
    return false;
  }
  signal_ = signal;
  axes_ = axes;
  settle_samples_ = samples(signal.settle_s, dt_s_);
  window_samples_ = samples(signal.window_s, dt_s_);
  taper_samples_ = samples(signal.taper_s, dt_s_);
  const double window_s = static_cast<double>(window_samples_) * dt_s_;
  for (std::size_t j = 0; j < kMaxTestFrequencies; ++j) {
    const bool used = j < signal.frequency_count;
    frequencies_hz_[j] =
        used ? static_cast<double>(bin_of(signal.frequencies_hz[j], window_samples_, dt_s_)) /
                   window_s
             : 0.0;
    phasor_[j] = {1.0, 0.0};
    advance_[j] = std::polar(1.0, 2.0 * std::numbers::pi * frequencies_hz_[j] * dt_s_);
  }
  for (auto& per_axis : sum_x_) per_axis.fill({});
  for (auto& per_axis : sum_i_) per_axis.fill({});
  estimates_.fill(StiffnessEstimate{});
  min_speed_hz_ = INFINITY;
  max_speed_hz_ = -INFINITY;
  k_ = 0;
  running_ = true;
  done_ = false;
  return true;
}

void StiffnessIdentifier::abort() noexcept {
  running_ = false;
  done_ = false;
}

std::complex<double> StiffnessIdentifier::current_per_displacement(std::size_t axis,
                                                                   std::size_t j) const noexcept {
  if (axis >= kMaxAxes || j >= kMaxTestFrequencies) return {};
  return sum_i_[axis][j] / sum_x_[axis][j];
}

void StiffnessIdentifier::step(const AxisArray& displacement_m, const AxisArray& current_A,
                               double speed_hz, AxisArray& injection_A) noexcept {
  injection_A.fill(0.0);
  if (!running_) return;
  const std::size_t count = signal_.frequency_count;
  const std::uint64_t window_end = settle_samples_ + window_samples_;
  double ramp = 1.0;
  if (k_ < settle_samples_) {
    ramp = 0.5 * (1.0 - std::cos(std::numbers::pi * static_cast<double>(k_) /
                                 static_cast<double>(settle_samples_)));
  } else if (k_ >= window_end) {
    ramp = 0.5 * (1.0 + std::cos(std::numbers::pi * static_cast<double>(k_ - window_end) /
                                 static_cast<double>(taper_samples_)));
  }
  double tone = 0.0;
  for (std::size_t j = 0; j < count; ++j) tone += phasor_[j].imag();
  const double injection = signal_.amplitude_A * ramp * tone;
  for (std::size_t a = 0; a < axes_; ++a) injection_A[a] = injection;

  if (k_ >= settle_samples_ && k_ < window_end) {
    // A non-finite speed counts as any speed: the overlap check then fails safe.
    const double speed = std::isfinite(speed_hz) ? std::abs(speed_hz) : INFINITY;
    min_speed_hz_ = std::min(min_speed_hz_, std::isfinite(speed) ? speed : 0.0);
    max_speed_hz_ = std::max(max_speed_hz_, speed);
    // Periodic Hann window over the DFT's samples.
    const double n = static_cast<double>(k_ - settle_samples_);
    const double w =
        0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * n / static_cast<double>(window_samples_));
    for (std::size_t a = 0; a < axes_; ++a) {
      // A non-finite sample poisons that axis's sums: its estimate comes out invalid.
      const double x = w * displacement_m[a];
      const double i = w * current_A[a];
      for (std::size_t j = 0; j < count; ++j) {
        const std::complex<double> reference = std::conj(phasor_[j]);
        sum_x_[a][j] += x * reference;
        sum_i_[a][j] += i * reference;
      }
    }
  }
  for (std::size_t j = 0; j < count; ++j) {
    const std::complex<double> p = phasor_[j] * advance_[j];
    phasor_[j] = p * (1.5 - 0.5 * std::norm(p));  // keeps |p| at 1 to rounding
  }
  ++k_;
  if (k_ >= window_end + taper_samples_) finish();
}

void StiffnessIdentifier::finish() noexcept {
  const std::size_t count = signal_.frequency_count;
  std::array<double, kMaxTestFrequencies> omega{};
  for (std::size_t j = 0; j < count; ++j) omega[j] = 2.0 * std::numbers::pi * frequencies_hz_[j];
  // Single-sided amplitude of an exact-bin tone: 4 |sum| / N (Hann coherent gain 1/2).
  const double to_amplitude = 4.0 / static_cast<double>(window_samples_);
  const double guard_hz = 2.0 / (static_cast<double>(window_samples_) * dt_s_);
  bool overlap = false;
  for (std::size_t j = 0; j < count; ++j) {
    for (int order = 1; order <= kCheckedRotorOrders; ++order) {
      const double f = frequencies_hz_[j];
      overlap = overlap ||
                (f >= order * min_speed_hz_ - guard_hz && f <= order * max_speed_hz_ + guard_hz);
    }
  }
  for (std::size_t a = 0; a < axes_; ++a) {
    std::array<std::complex<double>, kMaxTestFrequencies> h{};
    double smallest = INFINITY;
    for (std::size_t j = 0; j < count; ++j) {
      h[j] = sum_i_[a][j] / sum_x_[a][j];
      smallest = std::min(smallest, to_amplitude * std::abs(sum_x_[a][j]));
    }
    StiffnessEstimate e = solve_stiffness(mass_kg_, std::span<const double>(omega.data(), count),
                                          std::span<const std::complex<double>>(h.data(), count),
                                          signal_.max_phase_residual_rad);
    e.min_displacement_m = std::isfinite(smallest) ? smallest : 0.0;
    if (!(std::isfinite(smallest) && smallest > 0.0)) e.valid = false;
    e.rotor_harmonic_overlap = overlap;
    if (overlap) e.valid = false;
    estimates_[a] = e;
  }
  running_ = false;
  done_ = true;
}

}  // namespace ambd::control
