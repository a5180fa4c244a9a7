#pragma once
// LQR design for the two double integrators that paper B's inverse leaves (eqs 14-19).
// Analysis (design) time: allocates, throws.
#include <array>

#include <Eigen/Core>

#include "control/controllers/decoupled_lqr_controller.hpp"
#include "control/controllers/decoupled_lqr_form.hpp"
#include "control/design/riccati.hpp"

namespace ambd::control {

struct DecoupledLqrSpec {
  std::array<double, 4> q{8e11, 3e7, 8e11, 3e7};  ///< diag Q over [x, x', y, y'] (paper B)
  std::array<double, 2> r{1.0, 1.0};              ///< diag R over [phi_x, phi_y] (paper B: I)
  LqrForm form = LqrForm::kDiscrete;
  double ts_s = 1e-4;                      ///< control period (kDiscrete)
  double amplifier_time_constant_s = 0.0;  ///< T_AMP of eq (7) (kDiscrete; > 0)
  int delay_samples = 1;                   ///< computation delay (kDiscrete), 0..kMaxDelaySamples
};

struct DecoupledLqr {
  DecoupledLqrSpec spec;
  int states_per_axis = 2;
  /// The design model (axis x's states first, then axis y's) and its LQR solution; K is
  /// 2 x (2 states_per_axis), Phi = -K z.
  Eigen::MatrixXd a;
  Eigen::MatrixXd b;
  LqrDesign lqr;
};

/// Builds the design model and solves its Riccati equation. Throws std::invalid_argument for
/// weights that are not finite (q >= 0, r > 0), a bad period, time constant or delay; and
/// std::domain_error from the solver.
[[nodiscard]] DecoupledLqr design_decoupled_lqr(const DecoupledLqrSpec& spec);

/// The design problem of a controller's parameters at period ts_s.
[[nodiscard]] DecoupledLqrSpec decoupled_lqr_spec(const DecoupledLqrParams& params, double ts_s);

/// Designs the LQR of params (design_decoupled_lqr) and builds the controller with its gain.
/// Throws as both do.
[[nodiscard]] DecoupledLqrController make_decoupled_lqr_controller(const DecoupledLqrParams& params,
                                                                   const PidGains& fallback_gains,
                                                                   const AxisArray& fallback_bias_A,
                                                                   double ts_s);

/// The discrete design model of one axis (kDiscrete): z = [x, x', phi_{k-1}, ...,
/// phi_{k-1-delay}], z_{k+1} = A z_k + B phi_k. Exposed for tests.
void decoupled_axis_model(double ts_s, double amplifier_time_constant_s, int delay_samples,
                          Eigen::MatrixXd& a, Eigen::MatrixXd& b);

}  // namespace ambd::control
