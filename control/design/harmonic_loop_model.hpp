#pragma once
// The sampled closed loop of one radial bearing plane under paper A's compound controller
// (PID + plug-in repetitive control + adaptive notch + stiffness compensation), linear at a fixed
// rotor speed, as a state-transition matrix whose eigenvalues decide stability. Analysis time
// only (dynamic Eigen matrices, allocates).
//
// Complex plane signal. The plane's two axes x, y are written as c = x + j y. The plant must be
// isotropic and decoupled (model A: sample_axis_plant checks it), or one mode of a mirror-symmetric
// two-plane rotor (model C: modal_reduction.hpp, whose conical channel has complex coefficients
// from the gyroscopic coupling; the plant channel is complex for that), and every per-axis part
// (PID, RC filters, G_cm) has real coefficients, so it acts on c as on each axis; the notch
// (control/controllers/adaptive_notch.hpp) and the feed-forward of the target (a complex gain on
// the plane's phasor, compound_controller.hpp) are complex-linear in c. The plane is then ONE
// complex linear system c_{k+1} = A c_k of the size of one axis, and the real two-axis loop's
// eigenvalues are those of A and their conjugates: same spectral radius, half the dimension.
//
// One period, as CompoundController::step runs it (d the sensed displacement, runout left out: it
// is an input, not a dynamic):
//   notch:  e = d - z,  x_hat = z,  z' = e^{j Omega Ts} (z + kappa e)
//   PID:    difference equation of Pid on the error -e (zero reference)
//   G_cm:   direct  t = -eps1 (k_x/k_i) x_hat;  resonant  t = -eps1 xi0, xi' = Phi xi + Gam (i +
//   (k_x/k_i) x_hat) ff:     u += (1 + j Omega / w_a) e^{j Omega T_d} t   (gcm_feedforward) RC: u
//   += K_rc G2 Q [memory read] G1' (i - t) plant:  u held by the ZOH after delay_samples of
//   computation delay; i the sampled coil current.
//
// The RC's angle-indexed memory, linearised (the choice this analysis makes). At a constant speed
// the memory is an exact one-revolution recursion v_k = c v(theta_k - 2 pi) + e_k read at
// theta_k + lead - 2 pi (angle_memory.hpp), with per-tooth coefficients c: 0 for DC (the angular
// mean of the last revolution is removed, repetitive_controller.hpp), the 1x forgetting for +-1x
// while the notch runs, a_f for every other harmonic. It is modelled in harmonic coordinates: one
// first-order mode per harmonic h (frequency h Omega, h = -H .. H, DC left out)
//     m_h' = rho_h m_h + e,   rho_h = c_h^{1/N} e^{j h Omega Ts},
//     read = sum_h g_h (rho_h m_h + e),   g_h = a_f^{N1/N - 1} e^{j h Omega N1 Ts} / N,
// N = fs / f samples per revolution (any real), N1 the lead in samples. For an integer N, the
// full set of N harmonics and all teeth equal this IS the delay line q^-(N - N1) / (1 - a q^-N)
// (partial fractions; tests/unit/harmonic_loop_model_test.cpp checks it); for a non-integer N it
// is the ideal band-limited memory that the angle interpolation approximates (its per-pass gain
// error is below 1e-4 up to 5x, angle_memory.hpp). The model-check scripts use the other exact
// form, a delay line of integer N at speeds with whole samples per revolution.
// Truncation: at low speed N is large (1000 at 10 Hz) and the harmonics are limited to
// |h| <= max_harmonics (default 40: complete above fs / 81 = 123 Hz at 10 kHz). The harmonics
// left out are those far above the notch and the 1x interplay; their stability is the RC's
// small-gain condition (31)/(32), checked over every frequency by harmonic_stability.hpp.
#include <complex>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/controllers/pid.hpp"
#include "control/controllers/repetitive_controller.hpp"
#include "control/controllers/stiffness_compensation.hpp"
#include "control/dsp/biquad.hpp"
#include "control/plant/linear_model.hpp"

namespace ambd::control {

class CompoundController;

/// The continuous channel of a SampledAxisPlant: x' = a x + b u, displacement c_x x, current
/// c_i x. Complex: a plane channel written in c = x + j y (real for a single axis; complex for a
/// rotor mode with gyroscopic coupling, control/design/modal_reduction.hpp).
struct AxisChannel {
  Eigen::MatrixXcd a;
  Eigen::VectorXcd b;
  Eigen::RowVectorXcd c_x;
  Eigen::RowVectorXcd c_i;
  std::vector<std::string> state_names;
};

/// One plane channel sampled by zero-order hold: held current reference u [A] -> sensed
/// displacement x [m] and coil current i [A] (the current is the state the input drives), all
/// complex signals c = x + j y of the plane (or of a rotor mode).
struct SampledAxisPlant {
  Eigen::MatrixXcd a;
  Eigen::VectorXcd b;
  Eigen::RowVectorXcd c_x;
  Eigen::RowVectorXcd c_i;
  double ts_s = 0.0;
  AxisChannel continuous;  ///< the same channel before sampling (reduced)
};

/// ZOH of a complex channel (exact: through its real form [[P, -Q], [Q, P]]).
[[nodiscard]] SampledAxisPlant sample_channel(const AxisChannel& channel, double ts_s);

/// The channel of axis `axis` reduced to the states its input reaches (a decoupled plant's other
/// axes drop out), sampled with ZOH. Throws std::invalid_argument if the axis is out of range,
/// its input drives no single state (no amplifier current state) or drives another axis's
/// output (coupled axes, model C).
[[nodiscard]] SampledAxisPlant sample_axis_plant(const plant::LinearModel& model, std::size_t axis,
                                                 double ts_s);

/// Throws std::invalid_argument unless axes first, first + 1 of the model have the same channel
/// (the complex plane signal needs an isotropic plane).
void require_isotropic_plane(const plant::LinearModel& model, std::size_t first_axis, double ts_s);

/// What the analysis needs of a compound controller's design (one axis; every axis is alike).
struct HarmonicDesign {
  double ts_s = 1e-4;
  int delay_samples = 1;  ///< computation delay of the loop (the scenario's)
  PidGains pid_gains;
  PidDifferenceEquation pid;
  bool rc = true;
  bool anf = true;
  bool gcm = true;
  RepetitiveControllerParams rc_params;
  /// The per-revolution coefficient of the RC's +-1x teeth: min(1x forgetting, a_f).
  double rc_tooth_1x = 0.999;
  BiquadCoefficients rc_input;                ///< G1' as implemented
  std::vector<BiquadCoefficients> rc_output;  ///< G2^n2 Q^nq as implemented
  double eps_rad_s = 5.0;
  double theta_rad = 0.0;  ///< adaptive_notch.hpp convention
  StiffnessCompensationParams gcm_params;
  bool gcm_feedforward = false;
  double amplifier_bandwidth_rad_s = 0.0;
  double current_loop_delay_s = 0.0;
};

/// The design of a built compound controller, loop delay added.
[[nodiscard]] HarmonicDesign harmonic_design(const CompoundController& controller,
                                             int delay_samples);

/// The RC's compensator without its memory and gain: G1'(z) G2 Q(z) e^{j w N1 Ts} (as implemented).
[[nodiscard]] std::complex<double> rc_compensator_unit_gain(const HarmonicDesign& d,
                                                            double omega_rad_s);

struct HarmonicModelOptions {
  int max_harmonics = 40;  ///< |h| <= this in the RC memory's harmonic model
  /// The memory's DC tooth is emptied every revolution (the implemented RC); false keeps a_f
  /// there too (a plain delay line, for checks against one).
  bool dc_tooth_removed = true;
};

/// The closed loop of one plane at a fixed speed (see the header comment).
class PlaneClosedLoop {
 public:
  /// Throws std::invalid_argument for a speed <= 0 or an RC without at least one harmonic.
  PlaneClosedLoop(const SampledAxisPlant& plant, const HarmonicDesign& design, double speed_hz,
                  HarmonicModelOptions options = {});

  /// The complex state-transition matrix with the notch at theta_rad (the design's other values).
  [[nodiscard]] Eigen::MatrixXcd matrix(double theta_rad) const;
  /// The same with the notch's eps and the RC's gain replaced.
  [[nodiscard]] Eigen::MatrixXcd matrix(double theta_rad, double eps_rad_s,
                                        double rc_gain_A_per_A) const;
  /// max |eigenvalue| of matrix(theta_rad) (after balancing).
  [[nodiscard]] double spectral_radius(double theta_rad) const;
  [[nodiscard]] double spectral_radius(double theta_rad, double eps_rad_s,
                                       double rc_gain_A_per_A) const;

  /// S1 as the notch sees it at z = e^{j Omega Ts}: -e/x_hat with the notch loop broken (the
  /// estimate an external input), every other part closed. Condition (36), corrected sign:
  /// stable for |arg S1 + theta| < 90 deg.
  [[nodiscard]] std::complex<double> notch_sensitivity(double rc_gain_A_per_A) const;
  [[nodiscard]] std::complex<double> notch_sensitivity() const {
    return notch_sensitivity(design_.rc_params.gain_A_per_A);
  }
  /// S2 as a resonant G_cm integrator sees it at z = e^{j Omega Ts}: -(i + (k_x/k_i) x_hat)/t
  /// with the G_cm broken at its target t (notch and RC closed). Condition (41): Re S2 < 0.
  [[nodiscard]] std::complex<double> stiffness_sensitivity() const;

  [[nodiscard]] const HarmonicDesign& design() const noexcept { return design_; }
  [[nodiscard]] double speed_hz() const noexcept { return speed_hz_; }
  [[nodiscard]] double samples_per_revolution() const noexcept { return n_rev_; }
  [[nodiscard]] int rc_harmonics() const noexcept { return static_cast<int>(harmonics_.size()); }
  /// True if the memory model holds every harmonic below Nyquist (no truncation).
  [[nodiscard]] bool rc_complete() const noexcept { return complete_; }
  [[nodiscard]] Eigen::Index states() const noexcept { return n_; }
  /// The memory's read response (e -> read) of the harmonic model at a complex z (tests).
  [[nodiscard]] std::complex<double> memory_read_response(std::complex<double> z) const;

 private:
  enum class Broken { kNone, kNotch, kTarget };
  struct Linear {
    Eigen::MatrixXcd a;
    Eigen::VectorXcd b;
    Eigen::RowVectorXcd c;
    std::complex<double> d;
  };
  struct Harmonic {
    int order;
    std::complex<double> rho;
    std::complex<double> g;
  };
  // One period: next state from s and the external input (the broken signal), and the output
  // of the broken loop (notch: e; target: i + ratio x_hat).
  void step(const Eigen::VectorXcd& s, std::complex<double> ext, Broken broken,
            std::complex<double> kappa, double rc_gain, Eigen::VectorXcd& next,
            std::complex<double>& out) const;
  [[nodiscard]] Linear linear(Broken broken, std::complex<double> kappa, double rc_gain) const;
  [[nodiscard]] std::complex<double> kappa(double theta_rad, double eps_rad_s) const;

  SampledAxisPlant plant_;
  HarmonicDesign design_;
  double speed_hz_;
  double omega_rad_s_;
  double n_rev_;
  bool complete_ = true;
  std::vector<Harmonic> harmonics_;
  std::complex<double> rotation_;    // e^{j Omega Ts}
  std::complex<double> ff_inverse_;  // (1 + j Omega / w_a) e^{j Omega T_d}
  Eigen::Matrix2d osc_phi_;          // resonant G_cm oscillator (ZOH)
  Eigen::Vector2d osc_gamma_;
  // State layout.
  Eigen::Index n_ = 0;
  Eigen::Index i_plant_ = 0, n_plant_ = 0, i_delay_ = 0, i_pid_ = 0, i_notch_ = -1, i_osc_ = -1,
               i_rc_in_ = -1, i_modes_ = -1, i_rc_out_ = -1;
};

/// The one state that input `input` of m drives directly: its amplifier's coil current. Throws
/// std::invalid_argument "<who>: an input drives several states" (or "no state").
[[nodiscard]] Eigen::Index driven_state(const plant::LinearModel& m, Eigen::Index input,
                                        const char* who);

/// Balances a in place (Parlett-Reinsch, powers of two): a <- S^-1 a S with S = diag(the
/// returned scale factors).
Eigen::VectorXd balance(Eigen::MatrixXcd& a);

/// max |eigenvalue| of a complex matrix, balanced first (the loop's states mix metres and amperes).
[[nodiscard]] double spectral_radius(Eigen::MatrixXcd a);

}  // namespace ambd::control
