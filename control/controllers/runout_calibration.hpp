#pragma once
// Sensor runout: its calibrated harmonics per axis (RunoutTable), and the slow-roll estimator
// that measures them (RunoutEstimator).
//
// Why: runout is a displacement the sensor reports and the rotor does not make. Once the
// harmonic currents are removed, whatever 1x displacement the controller believes in is turned
// into a 1x force by the displacement-stiffness compensation (k_x times the 1x runout,
// REPORT.md A4/A6.5), so the 1x runout must be known and subtracted first (paper A, before eq
// (26)).
//
// How it is measured: at slow roll (a few Hz) the unbalance force m e Omega^2 is negligible. But
// the rotor is levitated and the loop reacts to runout like to any sensed displacement: under
// the PID the rotor MOVES by -T r and the sensor reads only S r (S = 1/(1 + L); for paper A's
// loop at 5..25 Hz |S| = 0.29..0.35), so the raw sensed harmonic is not the runout. The
// estimator therefore makes the PID blind at the calibrated orders: it subtracts its own
// estimate from what the PID sees (an adaptive harmonic notch per axis and order, in the rotor
// angle). Once converged the PID produces no current at those orders, the rotor makes no motion
// there but its (small) unbalance response, and the estimate IS the runout. Per axis a and
// order h, with x the sensed displacement and phi the rotor angle:
//     r_hat = sum_h Re(c_h e^{j h phi}),    eps_k = x_k - r_hat_k   (what the PID is given),
//     c_h <- c_h + 2 eps Ts e^{j theta} eps_k e^{-j h phi_k}.
// Open loop this converges at rate eps [1/s]; in the loop the error the update sees is S times
// the estimation error, so it converges at eps |S| cos(arg S(j h Omega) + theta) and needs
// |arg S + theta| < 90 deg (the notch's condition, adaptive_notch.hpp). Well below the loop's
// crossover an AMB loop has L real negative with |L| > 1 (the open-loop negative stiffness),
// so S is close to -|S| and theta = 180 deg is right (paper A's loop: arg S = -169 / 172 / 161
// deg at 5 / 15 / 25 Hz). The residual error at 1x is the free rotor's unbalance response
// m e Omega^2 / (m Omega^2 + k_x): 0.012 um at 5 Hz for paper A (1.33 um eccentricity).
// Orders that are not calibrated still move the rotor, and their response in eps_k makes the
// estimate ripple at the difference orders (2x and 4x for 3x/5x content and a 1x estimate):
// about eps B / (|h' - h| Omega) for a content of amplitude B at order h'. That ripple is
// periodic in the rotor angle, so the calibration's result is the estimate AVERAGED over the
// last whole revolution (revolution_average()), in which it cancels exactly at constant speed.
//
// Phasor convention: r(phi) = Re(c e^{j h phi}), phi the rotor angle from the once-per-rev mark.
// The plant's runout c_p sin(h phi + theta_p) is c = c_p e^{j (theta_p - pi/2)};
// amplitude_m() and sine_phase_rad() convert back.
//
// Everything after construction is real-time safe; non-finite inputs change nothing.
#include <array>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "control/dsp/axes.hpp"

namespace ambd::control {

inline constexpr std::size_t kMaxRunoutOrders = 8;
inline constexpr int kMaxRunoutOrder = 32;

/// The calibrated runout of every axis at a set of orders.
class RunoutTable {
 public:
  RunoutTable() noexcept = default;
  /// orders: distinct, each in 1..kMaxRunoutOrder, at most kMaxRunoutOrders; axes 1..kMaxAxes.
  /// Throws std::invalid_argument otherwise. All coefficients start at zero, not valid().
  RunoutTable(std::size_t axes, std::span<const int> orders);

  [[nodiscard]] std::size_t axes() const noexcept { return axes_; }
  [[nodiscard]] std::size_t order_count() const noexcept { return order_count_; }
  [[nodiscard]] int order(std::size_t i) const noexcept { return orders_[i]; }
  /// Index of order h in the table, or order_count() if absent.
  [[nodiscard]] std::size_t index_of(int h) const noexcept;

  /// Phasor c of order index i on axis a: r = Re(c e^{j h phi}).
  [[nodiscard]] std::complex<double> coefficient(std::size_t axis, std::size_t i) const noexcept {
    return coeff_[axis][i];
  }
  /// Real-time safe. False (nothing changed) for a bad index or a non-finite value.
  bool set_coefficient(std::size_t axis, std::size_t i, std::complex<double> c) noexcept;
  /// Real-time safe: sets c from the plant's form amplitude sin(h phi + phase).
  bool set_sine(std::size_t axis, std::size_t i, double amplitude_m, double phase_rad) noexcept;
  [[nodiscard]] double amplitude_m(std::size_t axis, std::size_t i) const noexcept;
  [[nodiscard]] double sine_phase_rad(std::size_t axis, std::size_t i) const noexcept;

  /// A table is valid once a calibration finished or one was loaded (set_valid).
  [[nodiscard]] bool valid() const noexcept { return valid_; }
  void set_valid(bool v) noexcept { valid_ = v; }

  /// Real-time safe: the runout of every axis at rotor angle phi, into out (entries past axes()
  /// zero). One sin/cos per call whatever the orders.
  void evaluate(double angle_rad, AxisArray& out) const noexcept;
  /// The same from rotor_phasor = e^{j angle} (no sin/cos at all).
  void evaluate(std::complex<double> rotor_phasor, AxisArray& out) const noexcept;

 private:
  std::size_t axes_ = 0;
  std::array<int, kMaxRunoutOrders> orders_{};
  std::size_t order_count_ = 0;
  std::array<std::array<std::complex<double>, kMaxRunoutOrders>, kMaxAxes> coeff_{};
  bool valid_ = false;
};

struct RunoutEstimatorParams {
  double dt_s = 1e-4;
  double eps_rad_s = 20.0;               ///< open-loop convergence rate; eps * dt_s <= 0.05
  double theta_rad = 3.141592653589793;  ///< correction phase: -arg S at slow roll (see above)
  /// A calibration is taken only once it has settled: its revolution average moved, between
  /// the last two revolutions, by at most this fraction of the table's largest amplitude.
  double settle_tolerance = 0.1;
};

[[nodiscard]] std::string_view runout_estimator_problem(const RunoutEstimatorParams& p) noexcept;

/// The slow-roll estimator. It holds its estimate in a RunoutTable of the same axes and orders.
class RunoutEstimator {
 public:
  /// Throws std::invalid_argument with the reason from runout_estimator_problem().
  RunoutEstimator(const RunoutEstimatorParams& params, const RunoutTable& layout);

  /// Real-time safe: one period. Writes eps = displacement - estimate into blind_m (what the
  /// PID should see) and updates the estimate. Non-finite samples pass through unchanged.
  void step(double angle_rad, const AxisArray& displacement_m, AxisArray& blind_m) noexcept;
  /// Real-time safe: estimate to zero.
  void reset() noexcept;

  /// The estimate so far (valid() false: it is not a finished calibration).
  [[nodiscard]] const RunoutTable& estimate() const noexcept { return estimate_; }
  /// The estimate averaged over the last completed revolution (the instantaneous estimate
  /// before the first one): what a calibration returns.
  [[nodiscard]] RunoutTable revolution_average() const noexcept;
  /// How much the revolution average moved between the last two completed revolutions, as a
  /// fraction of its largest amplitude (floor 1 nm); infinity before two revolutions.
  [[nodiscard]] double revolution_change() const noexcept { return revolution_change_; }
  /// Whether revolution_change() is within params().settle_tolerance.
  [[nodiscard]] bool settled() const noexcept {
    return revolution_change_ <= params_.settle_tolerance;
  }
  /// Whole revolutions completed since reset().
  [[nodiscard]] std::uint64_t revolutions() const noexcept { return revolutions_; }
  [[nodiscard]] const RunoutEstimatorParams& params() const noexcept { return params_; }
  [[nodiscard]] std::uint64_t samples() const noexcept { return samples_; }

 private:
  RunoutEstimatorParams params_;
  std::complex<double> gain_;  // 2 eps Ts e^{j theta}
  RunoutTable estimate_;
  RunoutTable sum_;      // angle-weighted sum of the estimate over the revolution in progress
  RunoutTable average_;  // the last completed revolution's average
  double travelled_rad_ = 0.0;
  double last_angle_rad_ = 0.0;
  std::uint64_t samples_ = 0;
  std::uint64_t revolutions_ = 0;
  double revolution_change_ = 0.0;  // set by reset()
};

}  // namespace ambd::control
