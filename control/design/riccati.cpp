#include "control/design/riccati.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace ambd::control {
namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Complex = std::complex<double>;

constexpr double kEps = std::numeric_limits<double>::epsilon();

void validate(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r,
              const char* who) {
  const Index n = a.rows();
  const std::string w(who);
  if (n == 0 || a.cols() != n || b.rows() != n || b.cols() == 0 || q.rows() != n || q.cols() != n ||
      r.rows() != b.cols() || r.cols() != b.cols()) {
    throw std::invalid_argument(w +
                                ": matrix sizes do not agree (A n x n, B n x m, Q n x n, "
                                "R m x m)");
  }
  if (!a.allFinite() || !b.allFinite() || !q.allFinite() || !r.allFinite()) {
    throw std::invalid_argument(w + ": non-finite entry");
  }
  if ((q - q.transpose()).norm() > 1e-12 * q.norm()) {
    throw std::invalid_argument(w + ": Q must be symmetric");
  }
  if ((r - r.transpose()).norm() > 1e-12 * r.norm() ||
      Eigen::LLT<MatrixXd>(r).info() != Eigen::Success) {
    throw std::invalid_argument(w + ": R must be symmetric positive definite");
  }
}

MatrixXd symmetric_part(const MatrixXd& m) {
  return 0.5 * (m + m.transpose());
}

// [c s; -conj(s) c] [f; g] = [r; 0] with c real (LAPACK zlartg).
void givens(Complex f, Complex g, double& c, Complex& s) {
  if (g == Complex(0.0)) {
    c = 1.0;
    s = 0.0;
    return;
  }
  if (f == Complex(0.0)) {
    c = 0.0;
    s = std::conj(g) / std::abs(g);
    return;
  }
  const double af = std::abs(f);
  const double norm = std::hypot(af, std::abs(g));
  c = af / norm;
  s = (f / af) * std::conj(g) / norm;
}

// Swaps the adjacent eigenvalues T(k,k) and T(k+1,k+1) of the complex Schur form H = U T U^H
// by one unitary rotation (LAPACK ztrexc), keeping T upper triangular.
void swap_adjacent(MatrixXcd& t, MatrixXcd& u, Index k) {
  const Index n = t.rows();
  const Complex t11 = t(k, k);
  const Complex t22 = t(k + 1, k + 1);
  double c = 0.0;
  Complex s;
  givens(t(k, k + 1), t22 - t11, c, s);
  for (Index j = k; j < n; ++j) {  // rows k, k+1 from the left: G T
    const Complex x = t(k, j);
    const Complex y = t(k + 1, j);
    t(k, j) = c * x + s * y;
    t(k + 1, j) = -std::conj(s) * x + c * y;
  }
  auto right = [&](MatrixXcd& m, Index rows) {  // columns k, k+1 from the right: M G^H
    for (Index i = 0; i < rows; ++i) {
      const Complex x = m(i, k);
      const Complex y = m(i, k + 1);
      m(i, k) = c * x + std::conj(s) * y;
      m(i, k + 1) = -s * x + c * y;
    }
  };
  right(t, k + 2);
  right(u, u.rows());
  t(k + 1, k) = 0.0;
  t(k, k) = t22;
  t(k + 1, k + 1) = t11;
}

// Solves A' X + X A + M = 0 through its Kronecker form (small n: design time only).
MatrixXd solve_lyapunov(const MatrixXd& a, const MatrixXd& m) {
  const Index n = a.rows();
  const MatrixXd eye = MatrixXd::Identity(n, n);
  MatrixXd big = MatrixXd::Zero(n * n, n * n);
  // vec(A'X) = (I kron A') vec X, vec(XA) = (A' kron I) vec X, column-major vec.
  for (Index i = 0; i < n; ++i) {
    for (Index j = 0; j < n; ++j) {
      big.block(i * n, j * n, n, n) += eye(i, j) * a.transpose() + a(j, i) * eye;
    }
  }
  const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(m.data(), n * n);
  const Eigen::VectorXd x = big.fullPivLu().solve(rhs);
  return symmetric_part(Eigen::Map<const MatrixXd>(x.data(), n, n));
}

bool hurwitz(const MatrixXd& m) {
  const Eigen::VectorXcd ev = m.eigenvalues();
  for (Index i = 0; i < ev.size(); ++i) {
    if (!(ev(i).real() < 0.0)) return false;
  }
  return true;
}

double spectral_radius(const MatrixXd& m) {
  return m.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

double continuous_are_residual(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q,
                               const MatrixXd& r, const MatrixXd& p) {
  const MatrixXd lin = a.transpose() * p + p * a;
  const MatrixXd quad = p * b * r.llt().solve(b.transpose() * p);
  const double scale = q.norm() + lin.norm() + quad.norm();
  return scale > 0.0 ? (lin - quad + q).norm() / scale : 0.0;
}

double discrete_are_residual(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q,
                             const MatrixXd& r, const MatrixXd& p) {
  const MatrixXd apa = a.transpose() * p * a;
  const MatrixXd s = r + b.transpose() * p * b;
  const MatrixXd pba = b.transpose() * p * a;
  const MatrixXd quad = pba.transpose() * s.llt().solve(pba);
  const double scale = p.norm() + apa.norm() + quad.norm() + q.norm();
  return scale > 0.0 ? (apa - quad + q - p).norm() / scale : 0.0;
}

MatrixXd solve_continuous_are(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q,
                              const MatrixXd& r) {
  validate(a, b, q, r, "solve_continuous_are");
  const Index n = a.rows();
  const MatrixXd g = b * r.llt().solve(b.transpose());
  MatrixXd h(2 * n, 2 * n);
  h << a, -g, -q, -a.transpose();

  Eigen::ComplexSchur<MatrixXcd> schur(h.cast<Complex>());
  if (schur.info() != Eigen::Success) {
    throw std::domain_error("solve_continuous_are: the Schur decomposition did not converge");
  }
  MatrixXcd t = schur.matrixT();
  MatrixXcd u = schur.matrixU();
  // An eigenvalue this close to the imaginary axis cannot be told stable from unstable.
  const double tol = 100.0 * kEps * h.norm();
  Index stable = 0;
  for (Index i = 0; i < 2 * n; ++i) {
    const double re = t(i, i).real();
    if (!(std::abs(re) > tol)) {
      throw std::domain_error(
          "solve_continuous_are: the Hamiltonian has an eigenvalue on the imaginary axis "
          "((A, B) not stabilisable or (Q, A) not detectable): no stabilising solution");
    }
    if (re < 0.0) ++stable;
  }
  if (stable != n) {
    throw std::domain_error(
        "solve_continuous_are: the Hamiltonian's spectrum is not split "
        "evenly: no stabilising solution");
  }
  // Bubble the stable eigenvalues to the top (adjacent swaps keep the form triangular).
  for (bool swapped = true; swapped;) {
    swapped = false;
    for (Index k = 0; k + 1 < 2 * n; ++k) {
      if (t(k, k).real() > 0.0 && t(k + 1, k + 1).real() < 0.0) {
        swap_adjacent(t, u, k);
        swapped = true;
      }
    }
  }
  const MatrixXcd u1 = u.topLeftCorner(n, n);
  const MatrixXcd u2 = u.bottomLeftCorner(n, n);
  // U1 is singular only without a stabilising solution. Its condition number is that of
  // (I + P^2)^(1/2), large when P spans many decades; Newton-Kleinman below repairs the accuracy.
  const Eigen::VectorXd sv = Eigen::JacobiSVD<MatrixXcd>(u1).singularValues();
  if (!(sv(n - 1) > 1e3 * kEps * sv(0))) {
    throw std::domain_error("solve_continuous_are: singular Schur basis: no stabilising solution");
  }
  const Eigen::PartialPivLU<MatrixXcd> lu(u1.transpose());
  // P = U2 U1^-1  <=>  U1' P' = U2'.
  const MatrixXcd pc = lu.solve(u2.transpose()).transpose();
  MatrixXd p = symmetric_part(pc.real());

  // Newton-Kleinman refinement from the (stabilising) Schur solution; a step is kept only if
  // its closed loop stays stable and the residual does not grow.
  double residual = continuous_are_residual(a, b, q, r, p);
  for (int step = 0; step < 3; ++step) {
    const MatrixXd k = r.llt().solve(b.transpose() * p);
    const MatrixXd acl = a - b * k;
    if (!hurwitz(acl)) break;
    const MatrixXd next = solve_lyapunov(acl, q + k.transpose() * r * k);
    if (!next.allFinite()) break;
    const double next_residual = continuous_are_residual(a, b, q, r, next);
    if (!(next_residual <= residual)) break;
    p = next;
    residual = next_residual;
  }
  if (!p.allFinite() || !(residual < 1e-8)) {
    throw std::domain_error("solve_continuous_are: no accurate stabilising solution (residual " +
                            std::to_string(residual) + ")");
  }
  return p;
}

MatrixXd solve_discrete_are(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q,
                            const MatrixXd& r) {
  validate(a, b, q, r, "solve_discrete_are");
  const Index n = a.rows();
  const MatrixXd eye = MatrixXd::Identity(n, n);
  MatrixXd ak = a;
  MatrixXd gk = symmetric_part(b * r.llt().solve(b.transpose()));
  MatrixXd hk = q;
  bool converged = false;
  for (int it = 0; it < 100 && !converged; ++it) {
    const Eigen::PartialPivLU<MatrixXd> w(eye + gk * hk);
    const MatrixXd w_a = w.solve(ak);
    const MatrixXd w_g = w.solve(gk);
    const MatrixXd h_next = symmetric_part(hk + ak.transpose() * hk * w_a);
    gk = symmetric_part(gk + ak * w_g * ak.transpose());
    ak = ak * w_a;
    if (!h_next.allFinite() || !gk.allFinite() || !ak.allFinite()) break;
    converged = (h_next - hk).norm() <= 1e-14 * h_next.norm() || ak.norm() == 0.0;
    hk = h_next;
  }
  const MatrixXd& p = hk;
  if (!converged || !p.allFinite()) {
    throw std::domain_error(
        "solve_discrete_are: the doubling iteration did not converge "
        "((A, B) not stabilisable or (Q, A) not detectable?)");
  }
  const MatrixXd k = (r + b.transpose() * p * b).llt().solve(b.transpose() * p * a);
  const double residual = discrete_are_residual(a, b, q, r, p);
  if (!(residual < 1e-8) || !(spectral_radius(a - b * k) < 1.0)) {
    throw std::domain_error("solve_discrete_are: no accurate stabilising solution (residual " +
                            std::to_string(residual) + ")");
  }
  return p;
}

LqrDesign lqr_continuous(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q,
                         const MatrixXd& r) {
  LqrDesign d;
  d.p = solve_continuous_are(a, b, q, r);
  d.k = r.llt().solve(b.transpose() * d.p);
  d.closed_loop_poles = (a - b * d.k).eigenvalues();
  return d;
}

LqrDesign lqr_discrete(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r) {
  LqrDesign d;
  d.p = solve_discrete_are(a, b, q, r);
  d.k = (r + b.transpose() * d.p * b).llt().solve(b.transpose() * d.p * a);
  d.closed_loop_poles = (a - b * d.k).eigenvalues();
  return d;
}

}  // namespace ambd::control
