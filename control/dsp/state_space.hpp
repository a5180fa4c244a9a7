#pragma once
// Linear state-space models for analysis (plant loops, closed-loop eigenvalues, frequency
// responses). Dynamic-size Eigen matrices: these allocate, so they are for design and checks,
// never for the control period.
#include <complex>

#include <Eigen/Core>

#include "control/dsp/transfer_function.hpp"

namespace ambd::control {

/// x' = A x + B u, y = C x + D u (ts_s == 0), or x_{k+1} = A x_k + B u_k, y_k = C x_k + D u_k
/// sampled every ts_s (ts_s > 0).
struct StateSpace {
  Eigen::MatrixXd A;  ///< n x n
  Eigen::MatrixXd B;  ///< n x inputs
  Eigen::MatrixXd C;  ///< outputs x n
  Eigen::MatrixXd D;  ///< outputs x inputs
  double ts_s = 0.0;  ///< 0: continuous time; > 0: the sampling period of a discrete model

  [[nodiscard]] bool discrete() const noexcept { return ts_s > 0.0; }
  [[nodiscard]] Eigen::Index states() const noexcept { return A.rows(); }
  [[nodiscard]] Eigen::Index inputs() const noexcept { return B.cols(); }
  [[nodiscard]] Eigen::Index outputs() const noexcept { return C.rows(); }
};

/// Throws std::invalid_argument unless the matrix sizes agree, every entry is finite and ts_s is
/// finite and >= 0.
void validate(const StateSpace& sys);

/// Controllable canonical form of a proper H(s): A has -a1 .. -an (monic denominator) in its
/// first row and ones below the diagonal, B = e1, D the direct feedthrough.
[[nodiscard]] StateSpace to_state_space(const ContinuousTf& h);

/// Exact zero-order-hold discretisation of a continuous model: [[Ad, Bd], [0, I]] =
/// exp([[A, B], [0, 0]] Ts); C and D unchanged. Exact for inputs held over each period, also
/// when A is singular (integrators). Throws std::invalid_argument if sys is already discrete.
[[nodiscard]] StateSpace zoh(const StateSpace& continuous, double ts_s);

/// C (x I - A)^-1 B + D at a complex x: x is s for a continuous model, z for a discrete one.
[[nodiscard]] Eigen::MatrixXcd evaluate(const StateSpace& sys, std::complex<double> x);

/// The response at omega: evaluate() at s = j omega (continuous) or z = e^{j omega Ts}
/// (discrete). outputs x inputs.
[[nodiscard]] Eigen::MatrixXcd frequency_response(const StateSpace& sys, double omega_rad_s);

/// The transfer function of a discrete single-input single-output model: a = det(zI - A) from
/// the Hessenberg form, b = a times the Markov parameters D, C B, C A B, ... truncated at the
/// order (full relative accuracy even when b is of order Ts^n). Throws
/// std::invalid_argument if sys is continuous or not 1 x 1.
[[nodiscard]] DiscreteTf to_discrete_tf(const StateSpace& discrete_siso);

}  // namespace ambd::control
