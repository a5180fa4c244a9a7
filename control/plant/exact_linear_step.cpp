#include "control/plant/exact_linear_step.hpp"

#include <unsupported/Eigen/MatrixFunctions>

namespace ambd::plant {
namespace {

/// Diagonal balancing (Parlett and Reinsch, as LAPACK's dgebal without permutations): powers
/// of two d with D^-1 M D's off-diagonal row and column sums alike. M mixes units (m, m/s, A;
/// the stiffness entry k_x/m dt ~ 20 against dt ~ 1e-4 the other way), and balancing brings
/// its norm from ~20 to ~0.5: a lower-degree Pade approximant without squarings, cheaper and
/// more accurate. Exact in floating point (powers of two). Real-time safe.
template <int K>
Eigen::Matrix<double, K, 1> balance(Eigen::Matrix<double, K, K>& m) noexcept {
  Eigen::Matrix<double, K, 1> d = Eigen::Matrix<double, K, 1>::Ones();
  for (int sweep = 0; sweep < 32; ++sweep) {
    bool changed = false;
    for (int i = 0; i < K; ++i) {
      double c = m.col(i).cwiseAbs().sum() - std::abs(m(i, i));
      double r = m.row(i).cwiseAbs().sum() - std::abs(m(i, i));
      if (c == 0.0 || r == 0.0) continue;  // inputs (no row) and the like: nothing to balance
      const double total = c + r;
      double f = 1.0;
      while (c < 0.5 * r) {
        c *= 2.0;
        r *= 0.5;
        f *= 2.0;
      }
      while (c >= 2.0 * r) {
        c *= 0.5;
        r *= 2.0;
        f *= 0.5;
      }
      if (c + r >= 0.95 * total) continue;
      d(i) *= f;
      m.col(i) *= f;
      m.row(i) /= f;
      changed = true;
    }
    if (!changed) break;
  }
  return d;
}

}  // namespace

template <int N, int U>
typename ExactLinearStep<N, U>::Rows ExactLinearStep<N, U>::rows(double dt_s,
                                                                 double speed_hz) const noexcept {
  using Augmented = Eigen::Matrix<double, kAugmented, kAugmented>;
  const double omega = 2.0 * std::numbers::pi * speed_hz;
  Augmented m = Augmented::Zero();
  m.template topLeftCorner<N, N>() = model_.a0 + omega * model_.a1;
  m.template block<N, U>(0, N) = model_.b;
  m.template block<N, 2>(0, N + U) = model_.g;
  m(N + U, N + U + 1) = -omega;  // q' = omega J q: q turns with the rotor
  m(N + U + 1, N + U) = omega;
  m *= dt_s;
  // e^{M} = D e^{D^-1 M D} D^-1.
  const Eigen::Matrix<double, kAugmented, 1> d = balance(m);
  const Augmented e = m.exp();
  Rows out;
  for (int j = 0; j < kAugmented; ++j) {
    for (int i = 0; i < N; ++i) out(i, j) = e(i, j) * (d(i) / d(j));
  }
  return out;
}

template class ExactLinearStep<6, 3>;
template class ExactLinearStep<12, 5>;

}  // namespace ambd::plant
