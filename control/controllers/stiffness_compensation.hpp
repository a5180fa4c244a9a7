#pragma once
// Displacement-stiffness compensation G_cm of paper A (Fig. 7, eqs (21)-(23)), one axis.
//
// Why: removing the synchronous current (the notch makes the PID blind at 1x, the repetitive
// controller removes what is left) does not remove the synchronous force on the housing,
// f = k_x x + k_i i: with i(j Omega) = 0 the displacement-stiffness part k_x x(j Omega) remains
// (paper eq (8); with the rotor spinning about its inertial axis x(j Omega) is the unbalance
// eccentricity). G_cm turns the notch's estimate of the true synchronous displacement x_hat
// (runout removed) into the current that cancels it, eq (26):
//     i(j Omega) = -(k_x / k_i) x_hat(j Omega),   so that f(j Omega) = k_x x + k_i i = 0 (27).
// Its output is a current TARGET: the repetitive controller is fed i - i_target (eq (23): the
// G_cm term enters the RC's input), so the measured current is driven onto it in closed loop.
//
// Two forms (k_x, k_i are the design values; a ratio error rho = (k_x/k_i)_plant /
// (k_x/k_i)_design leaves (1 - 1/rho) of the synchronous force):
// - kDirect: i_target = -eps1 (k_x / k_i) x_hat. eps1 = 1 is the exact compensation;
//   dimensionless. Reference model's "direct" form (REPORT.md A4); the fastest.
// - kResonant: paper eq (23) with the sign that makes it stable (REPORT.md A4):
//     i_target = -eps1 R(s) [i + (k_x / k_i) x_hat],   R(s) = s / (s^2 + Omega^2),
//   an integrator at Omega on the synchronous force error f/k_i, eps1 its rate [rad/s] (with
//   i tracking i_target the force error decays as e^{-eps1 t / 2}). R is the oscillator
//   xi' = [[0, -Omega], [Omega, 0]] xi + [1, 0] u discretised by zero-order hold with exact
//   e^{+-j Omega Ts} poles (plain Tustin would move them by Omega^3 Ts^2 / 12, REPORT.md A6.4);
//   Omega is the speed of each sample. Eq (23)'s factor A^2 / (x1^2 + x2^2) is 1 by eq (22).
//
// Real-time safe after construction; non-finite inputs change nothing (the last target is
// returned).
#include <cstdint>
#include <string_view>

namespace ambd::control {

enum class StiffnessCompensationForm { kDirect, kResonant };

struct StiffnessCompensationParams {
  double dt_s = 1e-4;
  double k_x_N_m = 2.8e6;  ///< design displacement stiffness (> 0 for a biased AMB)
  double k_i_N_A = 416.0;  ///< design current stiffness (non-zero)
  double eps1 = 1.0;       ///< kDirect: gain (1 = exact); kResonant: rate [rad/s]
  StiffnessCompensationForm form = StiffnessCompensationForm::kDirect;
};

[[nodiscard]] std::string_view stiffness_compensation_problem(
    const StiffnessCompensationParams& p) noexcept;

class StiffnessCompensation {
 public:
  /// Throws std::invalid_argument with the reason from stiffness_compensation_problem().
  explicit StiffnessCompensation(const StiffnessCompensationParams& params);

  /// Real-time safe: one period. x_hat_m the synchronous displacement at the bearing (runout
  /// removed), current_A the measured current, omega_rad_s the speed. Returns the target [A].
  double step(double x_hat_m, double current_A, double omega_rad_s) noexcept;
  /// Real-time safe.
  void reset() noexcept;
  /// Real-time safe: new k_x and k_i (e.g. identified on line, stiffness_identification.hpp),
  /// used from the next step; the state is kept. False (nothing changed) unless both are
  /// finite and k_i is non-zero.
  bool set_stiffness(double k_x_N_m, double k_i_N_A) noexcept;
  /// Real-time safe: a new eps1, used from the next step; the state is kept. False (nothing
  /// changed) if stiffness_compensation_problem() refuses it.
  bool set_eps1(double eps1) noexcept;

  [[nodiscard]] const StiffnessCompensationParams& params() const noexcept { return params_; }
  [[nodiscard]] double target_A() const noexcept { return target_A_; }
  [[nodiscard]] std::uint64_t rejected() const noexcept { return rejected_; }

 private:
  StiffnessCompensationParams params_;
  double ratio_A_per_m_;  // k_x / k_i
  double xi0_ = 0.0;      // R(s) state: xi0 = s/(s^2 + W^2) u, xi1 = W/(s^2 + W^2) u
  double xi1_ = 0.0;
  double target_A_ = 0.0;
  std::uint64_t rejected_ = 0;
};

}  // namespace ambd::control
