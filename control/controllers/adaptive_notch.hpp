#pragma once
// Variable-phase adaptive notch filter (ANF) of paper A (Li et al. 2024, eqs (14)-(15)): it
// estimates the synchronous (1x) component of the two radial displacements so that the PID can
// be fed the displacement without it (the rotor then spins about its inertial axis) and the
// displacement-stiffness compensation can be fed the estimate.
//
// Continuous law, written for the complex signal u = u1 + j u2 (x and y sensed displacement)
// and the complex estimate z = x1 + j x2:
//
//     dz/dt = j Omega z + eps e^{j theta} (u - z),          e = u - z  (the notch output).
//
// In real form: x1' = -Omega x2 + eps (cos th e1 - sin th e2),
//               x2' =  Omega x1 + eps (sin th e1 + cos th e2).
// For the complex tone u = e^{j w t}: E/U = (s - j Omega) / (s - j Omega + eps e^{j theta}) at
// s = j w, a notch at w = +Omega only, with its pole at s = j Omega - eps e^{j theta}.
//
// How this maps to the paper: for a forward synchronous whirl, u1 = A cos(Omega t + phi) and
// u2 = A sin(Omega t + phi) (y lags x by 90 deg, as paper A's plant states), i.e.
// u2 = -(s / Omega) u1. Substituting that quadrature relation into the real form above gives
// EXACTLY paper eq (15),
//     x1/u1 = [eps sin th s^2 + 2 Omega eps cos th s + eps^2 Omega - Omega^2 eps sin th]
//             / (Omega (s^2 + 2 eps cos th s + Omega^2 - 2 Omega eps sin th + eps^2)),
// and x1 / (u1 - x1) is then eq (14), G_ANF (checked symbolically; the tests check it
// numerically with paper_a_eq15_x1_over_u1 and paper_a_eq14_g_anf below). The denominator of
// (15) is |s - j Omega + eps e^{j theta}|^2 written out: the same pole pair.
//
// Discretisation (sampling period Ts, speed Omega_k measured at sample k): the matched
// pole-zero map of E/U, which keeps the notch zero EXACTLY at e^{j Omega Ts} (no Tustin warping:
// Tustin moves the notch by Omega^3 Ts^2 / 12 = 1.65 rad/s at 200 Hz and 10 kHz, which with
// eps = 5 rad/s leaves about -10 dB of depth) and the pole exactly at e^{(j Omega - c) Ts}:
//
//     e_k = u_k - z_k,   z_{k+1} = e^{j Omega_k Ts} (z_k + kappa e_k),
//     c = eps e^{j theta},   kappa = 1 - e^{-c Ts}  (= eps Ts e^{j theta} to first order),
//     E/U(q) = (q - e^{j Omega Ts}) / (q - e^{j Omega Ts} e^{-c Ts}).
//
// It is implemented in the rotor frame of its own phase reference phi_k (phi_{k+1} = phi_k +
// Omega_k Ts, wrapped): z_k = w_k e^{j phi_k}, w_{k+1} = w_k + kappa e_k e^{-j phi_k}; the same
// recursion, with one sin/cos per sample and no drift of |z| from repeated rotations. Because
// phi integrates the measured speed, Omega may change every sample. The rotor-frame estimate w
// is what the divergence monitor watches: it is constant once converged.
//
// Sign conventions (state them, a 180 deg slip here is a divergent rig):
// - Omega > 0 notches the forward whirl u1 = cos, u2 = sin. For the other direction pass a
//   negative Omega (the notch is then at -|Omega|).
// - Stability in a loop: with the PID loop closed, the notch sees e = S1 (d - z), S1 the
//   sensitivity from the notch's estimate to its output (S1 = 1 / (1 + loop gain), the paper's
//   S1, evaluated on the sampled loop at z = e^{j Omega Ts}). Its slow mode then moves by
//   ds/d(eps) = -e^{j theta} S1(j Omega): the loop is stable for
//       | arg S1(j Omega) + theta | < 90 deg,
//   the optimum being theta = -arg S1(j Omega). Paper eq (35)-(36) print -e^{-j theta} and
//   |arg S1 - theta| < 90 deg: a sign slip (shared/reference/model-check REPORT.md A1, A5).
//   For the reverse whirl S1(-j Omega) = conj S1(j Omega) for a real, isotropic loop, so the
//   stable theta is mirrored: theta(-Omega) = -theta(Omega).
// - Paper A's theta values (Table 1: -170 deg; 0 deg below 700 rad/s) are those of the
//   opposite sign of the correction term: theta_here = theta_paper - 180 deg. The reference
//   model (REPORT.md A5) finds the paper's schedule mirrored exactly this way.
//   theta_from_paper_a_rad() converts.
//
// Notch depth in practice is limited by the speed measurement, not by this filter: a constant
// speed error dOmega leaves a residual |e/u| = |dOmega| / |eps e^{j theta} + j dOmega| at the
// true synchronous frequency, and a speed ramp alpha [rad/s^2] leaves |e/u| = alpha Ts / (2 eps)
// (open loop), because the rotation uses the speed at the start of each sample.
//
// At Omega = 0 the notch estimates and removes the DC part of u (the levitation offset): do not
// run it at standstill; enabling it is the supervisor's business.
#include <complex>
#include <cstdint>
#include <numbers>
#include <string_view>

namespace ambd::control {

struct AdaptiveNotchParams {
  double dt_s = 1e-4;      ///< sampling period, > 0
  double eps_rad_s = 5.0;  ///< convergence factor, >= 0 (paper A: 5); open-loop 1/e time 1/eps
  double theta_rad = 0.0;  ///< phase of the correction, this file's convention (any real)
};

/// Why the parameters cannot be used, or an empty view if they can. Never allocates. Requires
/// finite values, dt_s > 0, eps_rad_s >= 0 and eps_rad_s * dt_s <= 0.5 (beyond that the
/// "notch" is a fast tracking filter and the first-order analysis above no longer applies).
[[nodiscard]] std::string_view adaptive_notch_problem(const AdaptiveNotchParams& p) noexcept;

/// One period's result of AdaptiveNotch::step.
struct AdaptiveNotchOutput {
  double e1 = 0.0;  ///< u1 - x1: the x displacement without its synchronous part (to the PID)
  double e2 = 0.0;  ///< u2 - x2
  double x1 = 0.0;  ///< estimate of the synchronous part of u1 used this period
  double x2 = 0.0;  ///< estimate of the synchronous part of u2
};

/// The variable-phase adaptive notch filter for one radial bearing plane (two axes in
/// quadrature). Stepping is real-time safe; construction validates and throws.
///
/// NaN guard: a sample with a non-finite u1, u2 or omega changes no state; step() returns the
/// estimate held and zero notch output (the PID then sees no error for that period rather than
/// a NaN) and rejected() counts it.
class AdaptiveNotch {
 public:
  /// Throws std::invalid_argument with the reason from adaptive_notch_problem().
  explicit AdaptiveNotch(const AdaptiveNotchParams& params);

  /// Real-time safe: one period. u1, u2 the sensed x and y displacement (any unit, the estimate
  /// is in the same unit), omega_rad_s the rotor speed measured this period (signed, see above).
  AdaptiveNotchOutput step(double u1, double u2, double omega_rad_s) noexcept;

  /// Real-time safe, at a period boundary: new phase (bumpless: the estimate does not move).
  /// Refused (false, nothing changed) if not finite.
  bool set_theta(double theta_rad) noexcept;
  /// Real-time safe: new convergence factor (bumpless). Refused if the result would fail
  /// adaptive_notch_problem().
  bool set_eps(double eps_rad_s) noexcept;
  /// Real-time safe: estimate and phase reference to zero (the rejected() count is kept).
  void reset() noexcept;

  /// The estimate z = x1 + j x2 that the next step() will use (after the last update).
  [[nodiscard]] std::complex<double> estimate() const noexcept;
  /// Its amplitude A = sqrt(x1^2 + x2^2) (paper eq (22)).
  [[nodiscard]] double amplitude() const noexcept { return std::abs(w_); }
  /// The estimate in the notch's rotating frame, w = z e^{-j phi}: constant in steady state.
  [[nodiscard]] std::complex<double> rotor_frame_estimate() const noexcept { return w_; }
  /// The phase reference phi in [-pi, pi): the integral of the speeds given so far.
  [[nodiscard]] double phase_rad() const noexcept { return phi_rad_; }

  [[nodiscard]] const AdaptiveNotchParams& params() const noexcept { return params_; }
  /// kappa = 1 - e^{-eps e^{j theta} Ts}, the correction gain per sample.
  [[nodiscard]] std::complex<double> correction_gain() const noexcept { return kappa_; }
  /// Samples rejected as non-finite since construction.
  [[nodiscard]] std::uint64_t rejected() const noexcept { return rejected_; }

  /// Analysis: the implemented discrete response of the output e to the complex tone
  /// u = e^{j w k Ts} (w signed: w > 0 a forward whirl) at a constant speed omega_rad_s,
  ///   E/U = (q - e^{j Omega Ts}) / (q - e^{j Omega Ts} e^{-c Ts}),  q = e^{j w Ts}.
  /// The estimate's response is 1 - E/U. A real tone on u1 alone is half at +w and half at -w.
  [[nodiscard]] std::complex<double> output_response(double omega_rad_s,
                                                     double w_rad_s) const noexcept;

 private:
  void update_gain() noexcept;
  /// Takes p if adaptive_notch_problem finds nothing wrong with it (state kept), else keeps the
  /// present parameters and returns false.
  bool adopt(const AdaptiveNotchParams& p) noexcept;

  AdaptiveNotchParams params_;
  std::complex<double> kappa_{0.0, 0.0};
  std::complex<double> w_{0.0, 0.0};  // rotor-frame estimate
  double phi_rad_ = 0.0;              // phase reference, wrapped to [-pi, pi)
  std::uint64_t rejected_ = 0;
};

/// Paper A's theta (its Table 1 and schedule) in this file's convention: theta_paper - pi.
[[nodiscard]] constexpr double theta_from_paper_a_rad(double theta_paper_rad) noexcept {
  return theta_paper_rad - std::numbers::pi;
}

/// First-order stability margin of the notch in a loop whose notch sensitivity at the
/// synchronous frequency is s1 (S1 at z = e^{j Omega Ts} of the sampled loop):
/// 90 deg - |arg s1 + theta| wrapped, in rad. > 0: the notch converges; < 0: it diverges.
[[nodiscard]] double notch_phase_margin_rad(std::complex<double> s1, double theta_rad) noexcept;

/// The theta with the largest first-order margin: -arg s1, wrapped to (-pi, pi].
[[nodiscard]] double notch_optimal_theta_rad(std::complex<double> s1) noexcept;

/// First-order decay rate [1/s] of the notch's slow mode in that loop (negative: it grows):
/// -ln|1 - kappa s1| / Ts, about eps |s1| cos(arg s1 + theta).
[[nodiscard]] double notch_convergence_rate_per_s(const AdaptiveNotchParams& p,
                                                  std::complex<double> s1) noexcept;

/// Analysis: the continuous response of the output to the complex tone e^{j w t},
/// (s - j Omega) / (s - j Omega + eps e^{j theta}) at s = j w.
[[nodiscard]] std::complex<double> anf_continuous_output_response(double eps_rad_s,
                                                                  double theta_rad,
                                                                  double omega_rad_s,
                                                                  double w_rad_s) noexcept;

/// Paper A eq (14) as printed: G_ANF(s) at s (the single-axis loop x1 = G_ANF (u1 - x1)).
[[nodiscard]] std::complex<double> paper_a_eq14_g_anf(double eps_rad_s, double theta_rad,
                                                      double omega_rad_s,
                                                      std::complex<double> s) noexcept;

/// Paper A eq (15) as printed: x1/u1 = G_ANF / (1 + G_ANF) at s.
[[nodiscard]] std::complex<double> paper_a_eq15_x1_over_u1(double eps_rad_s, double theta_rad,
                                                           double omega_rad_s,
                                                           std::complex<double> s) noexcept;

}  // namespace ambd::control
