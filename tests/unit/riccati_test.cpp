// The Riccati solvers against closed-form solutions: the double integrator (continuous: P and K
// in closed form; discrete: closed-loop poles from the return-difference equation) and scalar
// systems, plus the failure cases.
#include "control/design/riccati.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace ambd::control {
namespace {

using Eigen::MatrixXd;

MatrixXd m1(double v) {
  return MatrixXd::Constant(1, 1, v);
}

struct DoubleIntegrator {
  MatrixXd a = (MatrixXd(2, 2) << 0, 1, 0, 0).finished();
  MatrixXd b = (MatrixXd(2, 1) << 0, 1).finished();
};

// Sampled with a zero-order hold: x_{k+1} = [[1, T], [0, 1]] x_k + [T^2/2; T] u_k.
struct SampledDoubleIntegrator {
  explicit SampledDoubleIntegrator(double ts_s) {
    a << 1, ts_s, 0, 1;
    b << ts_s * ts_s / 2, ts_s;
  }
  MatrixXd a = MatrixXd(2, 2);
  MatrixXd b = MatrixXd(2, 1);
};

// Continuous double integrator, Q = diag(q1, q2), R = r: from the ARE's three scalar equations
// P12 = sqrt(q1 r), P22 = sqrt(r (q2 + 2 P12)), P11 = P12 P22 / r, K = [P12, P22] / r.
TEST(ContinuousAre, DoubleIntegratorMatchesClosedForm) {
  const DoubleIntegrator di;
  for (const auto& [q1, q2, r] : {std::tuple{8e11, 3e7, 1.0}, std::tuple{1.0, 0.0, 1.0},
                                  std::tuple{4.0, 9.0, 0.25}, std::tuple{1e6, 1e2, 1e-3}}) {
    const MatrixXd q = (MatrixXd(2, 2) << q1, 0, 0, q2).finished();
    const LqrDesign d = lqr_continuous(di.a, di.b, q, m1(r));
    const double p12 = std::sqrt(q1 * r);
    const double p22 = std::sqrt(r * (q2 + 2.0 * p12));
    const double p11 = p12 * p22 / r;
    EXPECT_NEAR(d.p(0, 0), p11, 1e-10 * p11) << q1;
    EXPECT_NEAR(d.p(0, 1), p12, 1e-10 * p12) << q1;
    EXPECT_NEAR(d.p(1, 0), p12, 1e-10 * p12) << q1;
    EXPECT_NEAR(d.p(1, 1), p22, 1e-10 * p22) << q1;
    EXPECT_NEAR(d.k(0, 0), p12 / r, 1e-10 * p12 / r);
    EXPECT_NEAR(d.k(0, 1), p22 / r, 1e-10 * p22 / r);
    EXPECT_LT(continuous_are_residual(di.a, di.b, q, m1(r), d.p), 1e-12);
  }
}

// Paper B eqs (15)-(19): Q = diag(8e11, 3e7, 8e11, 3e7), R = I on the two decoupled axes.
// K = [8.944e5, 5638] per axis, poles -163.4 and -5474.8 rad/s (model-check REPORT.md B).
TEST(ContinuousAre, PaperBDecoupledAxesGiveTheModelCheckGains) {
  MatrixXd a = MatrixXd::Zero(4, 4);
  a(0, 1) = a(2, 3) = 1.0;
  MatrixXd b = MatrixXd::Zero(4, 2);
  b(1, 0) = b(3, 1) = 1.0;
  const Eigen::Vector4d qd(8e11, 3e7, 8e11, 3e7);
  const LqrDesign d = lqr_continuous(a, b, qd.asDiagonal(), MatrixXd::Identity(2, 2));
  const double k1 = std::sqrt(8e11);
  const double k2 = std::sqrt(3e7 + 2.0 * k1);
  EXPECT_NEAR(d.k(0, 0), k1, 1e-9 * k1);
  EXPECT_NEAR(d.k(0, 1), k2, 1e-9 * k2);
  EXPECT_NEAR(d.k(1, 2), k1, 1e-9 * k1);
  EXPECT_NEAR(d.k(1, 3), k2, 1e-9 * k2);
  EXPECT_NEAR(std::abs(d.k(0, 2)) + std::abs(d.k(0, 3)) + std::abs(d.k(1, 0)) + std::abs(d.k(1, 1)),
              0.0, 1e-9 * k1);
  EXPECT_NEAR(k1, 8.944e5, 1e2);
  EXPECT_NEAR(k2, 5638.0, 1.0);
  // s^2 + k2 s + k1 = 0.
  const double slow = (-k2 + std::sqrt(k2 * k2 - 4 * k1)) / 2;
  const double fast = (-k2 - std::sqrt(k2 * k2 - 4 * k1)) / 2;
  EXPECT_NEAR(slow, -163.4, 0.1);
  EXPECT_NEAR(fast, -5474.8, 0.1);
  int matched = 0;
  for (Eigen::Index i = 0; i < d.closed_loop_poles.size(); ++i) {
    const std::complex<double> p = d.closed_loop_poles(i);
    EXPECT_NEAR(p.imag(), 0.0, 1e-6);
    if (std::abs(p.real() - slow) < 1e-6 * std::abs(slow) ||
        std::abs(p.real() - fast) < 1e-6 * std::abs(fast)) {
      ++matched;
    }
  }
  EXPECT_EQ(matched, 4);
}

// Scalar x' = a x + b u: 2 a P - P^2 b^2 / r + q = 0, P = r (a + sqrt(a^2 + q b^2 / r)) / b^2.
TEST(ContinuousAre, ScalarStableAndUnstable) {
  for (const auto& [a, b, q, r] : {std::tuple{2.0, 1.0, 3.0, 0.5}, std::tuple{-1.0, 0.3, 0.0, 1.0},
                                   std::tuple{358.0, 57.7, 1e4, 1e-2}}) {
    const MatrixXd p = solve_continuous_are(m1(a), m1(b), m1(q), m1(r));
    const double expected = r * (a + std::sqrt(a * a + q * b * b / r)) / (b * b);
    EXPECT_NEAR(p(0, 0), expected, 1e-10 * std::max(1.0, expected)) << a;
  }
}

// Scalar x_{k+1} = a x + b u: b^2 P^2 + (r (1 - a^2) - q b^2) P - q r = 0, positive root.
TEST(DiscreteAre, ScalarMatchesClosedForm) {
  for (const auto& [a, b, q, r] : {std::tuple{1.2, 1.0, 1.0, 1.0}, std::tuple{0.5, 2.0, 3.0, 0.1},
                                   std::tuple{1.0, 1e-4, 8e7, 1e-4}}) {
    const MatrixXd p = solve_discrete_are(m1(a), m1(b), m1(q), m1(r));
    const double bb = r * (1 - a * a) - q * b * b;
    const double expected = (-bb + std::sqrt(bb * bb + 4 * b * b * q * r)) / (2 * b * b);
    EXPECT_NEAR(p(0, 0), expected, 1e-10 * expected) << a;
  }
}

// Sampled double integrator, Q = diag(q1, q2), R = r. The return-difference equation
//   r D(z) D(1/z) + N(z)' Q N(1/z) = 0, D = (z - 1)^2, N = [T^2 (z + 1)/2, T (z - 1)],
// in w = z + 1/z reads r (2 - w)^2 + q1 T^4 (2 + w) / 4 + q2 T^2 (2 - w) = 0; its two roots
// give the closed-loop poles (the root inside the unit circle of z^2 - w z + 1 = 0 each), and
// for one input the poles fix K (Ackermann).
TEST(DiscreteAre, SampledDoubleIntegratorMatchesReturnDifference) {
  for (const auto& [ts, q1, q2, r] :
       {std::tuple{1e-4, 8e7, 3e3, 1e-4}, std::tuple{0.1, 1.0, 0.0, 1.0},
        std::tuple{0.5, 2.0, 1.0, 0.3}, std::tuple{1e-3, 1e6, 10.0, 1.0}}) {
    const SampledDoubleIntegrator di(ts);
    const MatrixXd q = (MatrixXd(2, 2) << q1, 0, 0, q2).finished();
    const LqrDesign d = lqr_discrete(di.a, di.b, q, m1(r));
    EXPECT_LT(discrete_are_residual(di.a, di.b, q, m1(r), d.p), 1e-12);

    using C = std::complex<double>;
    const double t2 = ts * ts;
    const double t4 = t2 * t2;
    const C qa = r;
    const C qb = -4 * r + q1 * t4 / 4 - q2 * t2;
    const C qc = 4 * r + q1 * t4 / 2 + 2 * q2 * t2;
    const C disc = std::sqrt(qb * qb - 4.0 * qa * qc);
    C poles[2];
    for (int i = 0; i < 2; ++i) {
      const C w = (-qb + (i == 0 ? 1.0 : -1.0) * disc) / (2.0 * qa);
      const C z = (w - std::sqrt(w * w - 4.0)) / 2.0;
      poles[i] = std::abs(z) < 1.0 ? z : 1.0 / z;
    }
    // Ackermann: K = [0 1] [B, AB]^-1 phi(A), phi(z) = z^2 - (p1 + p2) z + p1 p2.
    const double c1 = -(poles[0] + poles[1]).real();
    const double c0 = (poles[0] * poles[1]).real();
    const MatrixXd phi = di.a * di.a + c1 * di.a + c0 * MatrixXd::Identity(2, 2);
    MatrixXd ctrb(2, 2);
    ctrb << di.b, di.a * di.b;
    const MatrixXd k = (MatrixXd(1, 2) << 0, 1).finished() * ctrb.inverse() * phi;
    EXPECT_NEAR(d.k(0, 0), k(0, 0), 1e-7 * std::abs(k(0, 0))) << ts;
    EXPECT_NEAR(d.k(0, 1), k(0, 1), 1e-7 * std::abs(k(0, 1))) << ts;
  }
}

// With the weights of the sampled cost (Q Ts, R Ts) the discrete gains tend to the continuous
// ones as Ts -> 0, error O(Ts).
TEST(DiscreteAre, SampledGainsTendToContinuousOnes) {
  const DoubleIntegrator c;
  const MatrixXd q = (MatrixXd(2, 2) << 8e11, 0, 0, 3e7).finished();
  const LqrDesign kc = lqr_continuous(c.a, c.b, q, m1(1.0));
  double previous_error = 1.0;
  for (double ts : {1e-5, 1e-6, 1e-7}) {
    const SampledDoubleIntegrator d(ts);
    const LqrDesign kd = lqr_discrete(d.a, d.b, q * ts, m1(ts));
    const double error = std::abs(kd.k(0, 1) / kc.k(0, 1) - 1.0);
    EXPECT_LT(error, 10.0 * 5475.0 * ts) << ts;
    EXPECT_LT(error, previous_error);
    EXPECT_NEAR(kd.k(0, 0) / kc.k(0, 0), 1.0, 10.0 * 5475.0 * ts) << ts;
    previous_error = error;
  }
}

// A one-sample computation delay in the state makes A singular; doubling does not care.
TEST(DiscreteAre, SingularAFromADelayState) {
  const double ts = 1e-4;
  MatrixXd a = MatrixXd::Zero(3, 3);
  a << 1, ts, ts * ts / 2, 0, 1, ts, 0, 0, 0;
  MatrixXd b = MatrixXd::Zero(3, 1);
  b(2, 0) = 1.0;
  const MatrixXd q = Eigen::Vector3d(8e7, 3e3, 0.0).asDiagonal();
  const LqrDesign d = lqr_discrete(a, b, q, m1(ts));
  EXPECT_LT(discrete_are_residual(a, b, q, m1(ts), d.p), 1e-12);
  EXPECT_LT(d.closed_loop_poles.cwiseAbs().maxCoeff(), 1.0);
}

TEST(Riccati, UnstabilisableOrUndetectableHasNoSolution) {
  // An unstable mode the input cannot reach.
  MatrixXd a = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  MatrixXd b = (MatrixXd(2, 1) << 0, 1).finished();
  const MatrixXd q = MatrixXd::Identity(2, 2);
  EXPECT_THROW((void)solve_continuous_are(a, b, q, m1(1.0)), std::domain_error);
  MatrixXd ad = Eigen::Vector2d(1.5, 0.5).asDiagonal();
  EXPECT_THROW((void)solve_discrete_are(ad, b, q, m1(1.0)), std::domain_error);
  // An undamped oscillator Q does not see: Hamiltonian eigenvalues on the imaginary axis.
  const MatrixXd osc = (MatrixXd(2, 2) << 0, 1, -1, 0).finished();
  EXPECT_THROW((void)solve_continuous_are(osc, b, MatrixXd::Zero(2, 2), m1(1.0)),
               std::domain_error);
}

TEST(Riccati, BadArgumentsAreRejected) {
  const DoubleIntegrator di;
  const MatrixXd q = MatrixXd::Identity(2, 2);
  EXPECT_THROW((void)solve_continuous_are(di.a, di.b, q, m1(0.0)), std::invalid_argument);
  EXPECT_THROW((void)solve_continuous_are(di.a, di.b, MatrixXd::Identity(3, 3), m1(1.0)),
               std::invalid_argument);
  const MatrixXd asym = (MatrixXd(2, 2) << 1, 1, 0, 1).finished();
  EXPECT_THROW((void)solve_discrete_are(di.a, di.b, asym, m1(1.0)), std::invalid_argument);
  MatrixXd bad = di.a;
  bad(0, 0) = std::nan("");
  EXPECT_THROW((void)solve_discrete_are(bad, di.b, q, m1(1.0)), std::invalid_argument);
}

}  // namespace
}  // namespace ambd::control
