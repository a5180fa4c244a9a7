#pragma once
// Algebraic Riccati equations and the LQR gains they give, continuous and discrete. Analysis
// (design) time: dynamic-size Eigen matrices, allocates, throws. Nothing here runs per period.
#include <Eigen/Core>

namespace ambd::control {

/// The stabilising solution P = P' >= 0 of the continuous algebraic Riccati equation
///   A' P + P A - P B R^-1 B' P + Q = 0
/// by Laub's Schur method: the Hamiltonian H = [[A, -B R^-1 B'], [-Q, -A']] is brought to
/// complex Schur form, reordered so that its n stable eigenvalues come first, and P = U2 U1^-1
/// from the first n Schur vectors. Two Newton-Kleinman steps then refine P (each solves one
/// Lyapunov equation), which restores the digits the Schur vectors lose when Q and R differ by
/// many orders of magnitude (paper B: Q = 8e11, R = 1).
/// Throws std::invalid_argument for inconsistent sizes, non-finite entries, Q not symmetric or
/// R not symmetric positive definite; std::domain_error if no stabilising solution exists
/// (H has eigenvalues on the imaginary axis: (A, B) not stabilisable or (Q, A) not detectable).
[[nodiscard]] Eigen::MatrixXd solve_continuous_are(const Eigen::MatrixXd& a,
                                                   const Eigen::MatrixXd& b,
                                                   const Eigen::MatrixXd& q,
                                                   const Eigen::MatrixXd& r);

/// The stabilising solution P = P' >= 0 of the discrete algebraic Riccati equation
///   P = A' P A - A' P B (R + B' P B)^-1 B' P A + Q
/// by the structure-preserving doubling algorithm (Chu, Fan, Lin 2005): quadratic convergence,
/// and no inverse of A (a computation delay in the state makes A singular, which rules out the
/// symplectic-matrix Schur method). Checked afterwards: residual and |eig(A - B K)| < 1.
/// Throws as solve_continuous_are (std::domain_error when it does not converge to a
/// stabilising solution).
[[nodiscard]] Eigen::MatrixXd solve_discrete_are(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                                 const Eigen::MatrixXd& q,
                                                 const Eigen::MatrixXd& r);

/// A state-feedback law u = -K x and what it rests on.
struct LqrDesign {
  Eigen::MatrixXd k;                   ///< inputs x states
  Eigen::MatrixXd p;                   ///< the Riccati solution
  Eigen::VectorXcd closed_loop_poles;  ///< eig(A - B K): rad/s (continuous) or z (discrete)
};

/// Continuous LQR minimising int (x'Qx + u'Ru) dt: K = R^-1 B' P.
[[nodiscard]] LqrDesign lqr_continuous(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                       const Eigen::MatrixXd& q, const Eigen::MatrixXd& r);

/// Discrete LQR minimising sum (x_k'Qx_k + u_k'Ru_k): K = (R + B'PB)^-1 B' P A.
[[nodiscard]] LqrDesign lqr_discrete(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                     const Eigen::MatrixXd& q, const Eigen::MatrixXd& r);

/// The relative residual of a continuous ARE solution: ||A'P + PA - PBR^-1B'P + Q|| / (||Q||
/// + ||A'P + PA|| + ||PBR^-1B'P||) (Frobenius norms). For tests and checks.
[[nodiscard]] double continuous_are_residual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                             const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                                             const Eigen::MatrixXd& p);

/// The relative residual of a discrete ARE solution, scaled as continuous_are_residual.
[[nodiscard]] double discrete_are_residual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                           const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                                           const Eigen::MatrixXd& p);

}  // namespace ambd::control
