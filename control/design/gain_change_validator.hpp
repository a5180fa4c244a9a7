#pragma once
// The check a live gain change must pass before it reaches the controller: a new K_rc, notch
// theta or notch eps at the present speed is refused, with the condition that fails and by how
// much, if it would leave the sampled closed loop unstable (control/design/harmonic_stability.hpp).
// Analysis time (eigenvalue solves, tens of milliseconds): call it from the command path, never
// from the control period.
//
// Checks, in order (the first failure is the verdict):
//   1. the values themselves: finite, K_rc >= 0, eps as adaptive_notch_problem() accepts;
//   2. (32), the RC's small-gain bound at the present speed (sampled reading, the memory's a_f and
//      DC tooth): K_rc <= max_gain_fraction x bound;
//   3. the eigenvalues of the plane's closed loop at the present speed with the change: every
//      one inside the unit circle;
//   4. the same at theta -+ theta_margin_deg (a theta at the edge of its stable interval is
//      refused: the speed measurement and the plant move it).
// (36) is reported (first-order margin) but does not decide: for the full scheme it disagrees
// with the eigenvalues (REPORT.md A5), and the schedule is built from the eigenvalues.
//
// Two bearing planes with the modal notch (compound_controller.hpp, modal_reduction.hpp): the
// loop is two independent mode loops, so a change is checked on each mode with that mode's
// channel at the present speed and its own phase (K_rc and eps are shared), and the first mode
// that fails decides, named in the reason. There (32) is reported, not decisive: on the conical
// mode's complex (gyroscopic) channel the small-gain bound is far from the eigenvalues' verdict
// (model C at 200 Hz: 0.00038 A/A, binding between the RC's teeth next to the conical forward
// whirl, while the shipped 0.005 A/A has every eigenvalue inside: docs/stability.md).
#include <optional>
#include <span>
#include <string>

#include "control/design/harmonic_loop_model.hpp"

namespace ambd::control {

struct GainChange {
  std::optional<double> rc_gain_A_per_A;
  std::optional<double> theta_rad;
  std::optional<double> eps_rad_s;
  /// A modal notch's conical phase (validate_modal_gain_change only).
  std::optional<double> conical_theta_rad;
};

struct GainChangeLimits {
  double max_gain_fraction = 1.0;  ///< of the small-gain bound (32)
  bool gain_bound_decides = true;  ///< false: (32) is computed and reported only
  double theta_margin_deg = 5.0;   ///< theta -+ this must be stable too
  HarmonicModelOptions model;
};

struct GainChangeVerdict {
  bool accepted = false;
  /// "values", "(32)", "eigenvalues", "theta margin", or "" when accepted.
  std::string condition;
  /// How far from failing the deciding check is: K_rc bound / K_rc, 1 - max|lambda|, or the
  /// first-order (36) margin in degrees when accepted. Negative or below 1 where it fails.
  double margin = 0.0;
  std::string reason;  ///< one line for the operator
  double spectral_radius = 0.0;
  double gain_bound_A_per_A = 0.0;
  double first_order_margin_deg = 0.0;  ///< (36), information
};

/// present: the running design (its theta, eps, K_rc); the change replaces what it sets.
/// A change with a conical theta is refused ("values"): one plane has no conical mode.
[[nodiscard]] GainChangeVerdict validate_gain_change(const SampledAxisPlant& plant,
                                                     const HarmonicDesign& present, double speed_hz,
                                                     const GainChange& change,
                                                     const GainChangeLimits& limits = {});

/// One rotor mode as a change is checked on it: its channel at the present speed and the
/// running design as the mode sees it (modal_harmonic_design).
struct ModeUnderChange {
  std::string name;  ///< "translational", "conical"
  SampledAxisPlant plant;
  HarmonicDesign design;
};

/// modes: translational first, then conical. theta_rad changes the translational phase,
/// conical_theta_rad the conical one. Accepted if every mode accepts (the verdict is then the
/// mode with the smaller (36) margin's); otherwise the first mode's refusal, its reason prefixed
/// with the mode's name.
[[nodiscard]] GainChangeVerdict validate_modal_gain_change(std::span<const ModeUnderChange> modes,
                                                           double speed_hz,
                                                           const GainChange& change,
                                                           const GainChangeLimits& limits = {});

}  // namespace ambd::control
