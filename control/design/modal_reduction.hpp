#pragma once
// The two rotor modes of a mirror-symmetric two-plane rotor as two complex plane channels, for
// the harmonic stability analysis (harmonic_loop_model.hpp, harmonic_stability.hpp). Analysis
// time only (dynamic Eigen matrices, allocates).
//
// Four axes xA, yA, xB, yB (planes A and B, x and y in quadrature). With equal bearings and
// sensors at +-l the modal inputs u_A = u_B (translational) and u_A = -u_B (conical) and the
// modal outputs (A + B) / 2 and (A - B) / 2 decouple the plant exactly, and a rotor that is
// rotationally symmetric (the gyroscopic coupling is) acts on c = x + j y of each mode as one
// complex system: for a real state space with the block structure [[P, -Q], [Q, P]] in its x and
// y parts the complex system is P + jQ. The conical mode's Q is the gyroscopic term: it is not
// a real single-axis plant.
//
// The reduction is taken from the plant's LinearModel, not from a hand model: the complex input
// w0 = b_x - j b_y of the mode (b_x, b_y its real x and y input columns) lies in the +j
// eigenspace of the rotation that commutes with a rotationally symmetric A, and the Krylov
// space of A from w0 (Arnoldi, orthonormal, in balanced coordinates) is the mode's reachable
// part of that eigenspace. On its basis W: a_c = W^H A W, b_c = W^H w0, c_c = c_x W; its
// response is G_xx + j G_yx. The reduction is then checked against the real model's frequency
// response at +-10, 300, 3000 and 20000 rad/s: the complex channel must reproduce the mode's
// real 2 x 2 block (x and y inputs), the mode's inputs must not reach the other mode's outputs,
// and the two modes together must reach every state (no hidden dynamics), each to 1e-9
// relative. A plant that fails is refused with the reason.
#include "control/design/harmonic_loop_model.hpp"
#include "control/plant/linear_model.hpp"

namespace ambd::control {

enum class RotorMode { kTranslational, kConical };

/// "translational" / "conical".
[[nodiscard]] const char* rotor_mode_name(RotorMode mode) noexcept;

/// A mode's complex channel and what the exactness check measured.
struct ModalChannel {
  AxisChannel channel;  ///< continuous; displacement (A +- B) / 2, current (i_A +- i_B) / 2
  double reproduction_error = 0.0;  ///< max relative error of the complex channel's response
  double off_mode_coupling = 0.0;   ///< max relative response of the other mode's outputs
};

/// Throws std::invalid_argument with the reason if the model is not four axes with one driven
/// current state each, or the reduction is not exact (see the header comment).
[[nodiscard]] ModalChannel modal_channel(const plant::LinearModel& model, RotorMode mode);

/// modal_channel sampled with ZOH (sample_channel).
[[nodiscard]] SampledAxisPlant sample_modal_plant(const plant::LinearModel& model, RotorMode mode,
                                                  double ts_s);

/// What the analysis needs of a four-axis compound controller with the modal notch, for one mode:
/// the notch's phase is the mode's (notch.theta_rad / conical_theta_rad), and G_cm's bearing mix
/// x_bearing = a x_own + b x_other is the factor a + b (translational) or a - b (conical), folded
/// into the design's k_x. Every other part acts on the modal signal unchanged (linear, the same on
/// all axes). Throws std::invalid_argument unless the controller has 4 axes and modal_notch (with
/// one notch per bearing plane one phase serves both modes; this analysis refuses that).
[[nodiscard]] HarmonicDesign modal_harmonic_design(const CompoundController& controller,
                                                   int delay_samples, RotorMode mode);

}  // namespace ambd::control
