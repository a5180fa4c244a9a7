#pragma once
// Paper A's stability conditions (section 3.3) for the compound controller, evaluated on our
// model, and the eigenvalue-based notch phase (theta) schedule. Analysis time only.
//
// The paper's functions, as defined there, on one axis (i the measured coil current, u the
// command at the amplifier input, the PID loop L = C P_x closed):
//   S0 = P_i / (1 + L)             eq (28): the plant the RC sees, u_rc -> i
//   S1 = 1 / (1 + L')              eq (34): what the notch sees, -e / x_hat with the notch loop
//                                  broken; with the RC (G'_w of eq (13)) and G_cm in the loop it
//                                  is taken from the closed-loop model (PlaneClosedLoop)
//   S2                             eq (39): what a resonant G_cm sees, -(i + k_x/k_i x_hat) / t
// Conditions:
//   (31) 90 < gamma(w) < 270 deg,  gamma = arg X(w),  X = G_f Q e^{j w T1} S0 (the RC's loop
//        without K_rc; the paper writes gamma = theta_a + theta_b + T1 w)
//   (32) 0 < K_rc < 2 min|cos gamma| / max |X|  (the paper's form), beside the exact pointwise
//        bound min(-2 cos gamma / |X|) and the small-gain bound of the implemented memory,
//        max |c(w) + K_rc X(w)| < 1 (c = a_f, and the emptied DC tooth below Omega / 2)
//   (36) corrected sign: |arg S1(j Omega) + theta| < 90 deg (adaptive_notch.hpp); the paper
//        prints |arg S1 - theta| < 90 deg (REPORT.md A1)
//   (41) 90 < arg S2(j Omega) < 270 deg
// Two readings: kSampled is the loop as the controller runs it (ZOH, computation delay, the
// discrete PID and filters as implemented, up to Nyquist); kContinuous is the paper's (continuous
// PID, amplifier and G_f = (s + 1)/s G2^2, no delay), which REPORT.md A3 shows is about 3x too
// optimistic on K_rc.
//
// (36) and (41) are first-order: they predict where the slow notch (or G_cm) mode crosses the
// unit circle for small eps. For the full scheme the notch interacts with the RC's 1x tooth and
// they disagree with the eigenvalues (REPORT.md A5: 73 % agreement), so the schedule is taken
// from the eigenvalues (theta_stability) with (36) beside it.
#include <complex>
#include <functional>
#include <optional>
#include <vector>

#include "control/design/harmonic_loop_model.hpp"

namespace ambd::control {

enum class LoopReading { kSampled, kContinuous };

/// One axis's PID loop at omega: L, S1 = 1/(1 + L), S0 = P_i / (1 + L).
struct AxisSensitivities {
  std::complex<double> loop;
  std::complex<double> s1;
  std::complex<double> s0;
};
[[nodiscard]] AxisSensitivities axis_sensitivities(const SampledAxisPlant& plant,
                                                   const HarmonicDesign& design, double omega_rad_s,
                                                   LoopReading reading);

/// X(w) = G_f Q e^{j w T1} S0 of the chosen reading, without K_rc.
[[nodiscard]] std::complex<double> rc_loop_unit_gain(const SampledAxisPlant& plant,
                                                     const HarmonicDesign& design,
                                                     double omega_rad_s, LoopReading reading,
                                                     bool with_q = true);

struct RcConditionOptions {
  LoopReading reading = LoopReading::kSampled;
  bool with_q = true;
  double from_rad_s = 1.0;
  double to_rad_s = 0.0;  ///< 0: Nyquist (sampled) or 1e4 rad/s (continuous, as the paper)
  int points = 20000;     ///< log-spaced
  /// > 0: the small-gain bound with the memory's DC tooth emptied below Omega / 2, and (31)
  /// checked only from Omega / 2 up (below, the DC tooth does not model anything).
  double speed_hz = 0.0;
};

/// Conditions (31) and (32) over frequency. For a complex channel (a rotor mode with gyroscopic
/// coupling, modal_reduction.hpp) over -w as well (its response there is not the conjugate);
/// worst_phase_rad_s and bound_small_gain_rad_s are then signed.
struct RcCondition {
  double gamma_min_deg = 0.0;  ///< over the range, gamma in [0, 360)
  double gamma_max_deg = 0.0;
  bool phase_ok = false;                ///< (31) everywhere
  double phase_margin_deg = 0.0;        ///< min over w of 90 - |gamma - 180|
  double worst_phase_rad_s = 0.0;       ///< where it is smallest
  double max_x = 0.0;                   ///< max |X| (the paper's max K_b L)
  double min_abs_cos = 0.0;             ///< min |cos gamma|
  double bound_paper = 0.0;             ///< (32): 2 min|cos gamma| / max |X|  [A/A]
  double bound_pointwise = 0.0;         ///< min over w of -2 cos gamma / |X|  [A/A]
  double bound_small_gain = 0.0;        ///< with a_f (needs speed_hz > 0), else = pointwise
  double bound_small_gain_rad_s = 0.0;  ///< where it binds
};
[[nodiscard]] RcCondition evaluate_rc_condition(const SampledAxisPlant& plant,
                                                const HarmonicDesign& design,
                                                const RcConditionOptions& options = {});

/// The lead values N1 (samples, scanned from `from` to `to` by `step`) for which (31) holds:
/// closed intervals [first, last] of the scanned values.
struct LeadInterval {
  double from_samples;
  double to_samples;
};
[[nodiscard]] std::vector<LeadInterval> rc_lead_range(const SampledAxisPlant& plant,
                                                      HarmonicDesign design,
                                                      const RcConditionOptions& options,
                                                      double from, double to, double step);

/// Condition (36) at the loop's speed for theta.
struct NotchCondition {
  std::complex<double> s1;
  double arg_s1_deg = 0.0;
  double optimum_theta_deg = 0.0;  ///< -arg S1, wrapped to (-180, 180]
  double margin_deg = 0.0;         ///< 90 - |arg S1 + theta|: > 0 satisfies (36)
  /// The paper's printed form |arg S1 - theta_paper| < 90 deg with theta_paper = theta + 180
  /// (its notch sign, adaptive_notch.hpp): 90 - |arg S1 - theta_paper|.
  double paper_printed_margin_deg = 0.0;
};
[[nodiscard]] NotchCondition notch_condition(const PlaneClosedLoop& loop, double theta_rad);

/// Condition (41) at the loop's speed.
struct StiffnessCondition {
  std::complex<double> s2;
  double arg_s2_deg = 0.0;  ///< in [0, 360)
  double margin_deg = 0.0;  ///< 90 - |arg S2 - 180|: > 0 satisfies (41)
  bool applicable = false;  ///< only the resonant G_cm form has the integrator (41) is about
};
[[nodiscard]] StiffnessCondition stiffness_condition(const PlaneClosedLoop& loop);

/// A circular interval of theta [deg]: from in [-180, 180), to = from + width (may pass 180).
struct ThetaInterval {
  double from_deg = 0.0;
  double to_deg = 0.0;
  [[nodiscard]] double width_deg() const noexcept { return to_deg - from_deg; }
  [[nodiscard]] double centre_deg() const noexcept { return 0.5 * (from_deg + to_deg); }
  [[nodiscard]] bool contains(double theta_deg) const noexcept;
};

struct ThetaScanOptions {
  double grid_deg = 5.0;            ///< coarse scan (every point an eigenvalue solve)
  double edge_tolerance_deg = 0.1;  ///< edges refined by bisection to this
  HarmonicModelOptions model;
};

/// The theta stability of one speed: eigenvalue intervals, (36) beside them, the choice.
struct ThetaStability {
  double speed_hz = 0.0;
  double samples_per_revolution = 0.0;
  int rc_harmonics = 0;
  bool rc_complete = true;
  std::vector<ThetaInterval> stable;  ///< where every eigenvalue is inside the unit circle
  ThetaInterval first_order;          ///< (36): -arg S1 -+ 90 deg
  std::complex<double> s1;
  bool found = false;            ///< some theta is stable
  double theta_deg = 0.0;        ///< centre of the widest stable interval (wrapped); if none, the
                                 ///< grid theta with the smallest spectral radius
  double margin_deg = 0.0;       ///< half the widest interval's width (0 if none)
  double spectral_radius = 0.0;  ///< at theta_deg
};
[[nodiscard]] ThetaStability theta_stability(const SampledAxisPlant& plant,
                                             const HarmonicDesign& design, double speed_hz,
                                             const ThetaScanOptions& options = {});

/// theta_stability at from_hz, from_hz + step_hz, ... <= to_hz (+1e-9), with theta_deg
/// unwrapped along the speeds (neighbours less than 180 deg apart, as the schedule needs).
[[nodiscard]] std::vector<ThetaStability> theta_schedule(const SampledAxisPlant& plant,
                                                         const HarmonicDesign& design,
                                                         double from_hz, double to_hz,
                                                         double step_hz,
                                                         const ThetaScanOptions& options = {});

/// A plant channel that depends on the rotor speed (a rotor mode with gyroscopic coupling).
using PlantAtSpeed = std::function<SampledAxisPlant(double speed_hz)>;

/// theta_schedule with the plant taken at each speed.
[[nodiscard]] std::vector<ThetaStability> theta_schedule(const PlantAtSpeed& plant_at,
                                                         const HarmonicDesign& design,
                                                         double from_hz, double to_hz,
                                                         double step_hz,
                                                         const ThetaScanOptions& options = {});

/// The K_rc at which the loop (notch at theta, the design's eps) loses stability: bisection to
/// 0.1 % between a stable gain (0.001 upper) and upper; upper itself if that is still stable,
/// 0 if 0.001 upper is not. Assumes one crossing in between (checked at the ends only).
[[nodiscard]] double rc_gain_limit(const PlaneClosedLoop& loop, double theta_rad, double upper);

/// Wraps degrees to (-180, 180].
[[nodiscard]] double wrap_deg(double deg) noexcept;

}  // namespace ambd::control
