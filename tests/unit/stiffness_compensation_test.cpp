// Displacement-stiffness compensation: the direct form is the exact static map of eq (26); the
// resonant form of eq (23), with the current following its target, drives the synchronous force
// k_x x + k_i i to zero at the rate eps1 / 2 it is designed for.
#include "control/controllers/stiffness_compensation.hpp"

#include <cmath>
#include <complex>
#include <numbers>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;

TEST(StiffnessCompensation, DirectFormCancelsTheDisplacementStiffnessForce) {
  StiffnessCompensation g({kTs, 2.8e6, 416.0, 1.0, StiffnessCompensationForm::kDirect});
  const double x = 1.3e-6;
  const double i = g.step(x, 0.0, 1257.0);
  EXPECT_NEAR(2.8e6 * x + 416.0 * i, 0.0, 1e-12);
  StiffnessCompensation half({kTs, 2.8e6, 416.0, 0.5, StiffnessCompensationForm::kDirect});
  EXPECT_NEAR(2.8e6 * x + 416.0 * half.step(x, 0.0, 1257.0), 0.5 * 2.8e6 * x, 1e-12);
}

TEST(StiffnessCompensation, NewStiffnessCancelsTheForceOfThatPlant) {
  StiffnessCompensation g({kTs, 2.8e6, 416.0, 1.0, StiffnessCompensationForm::kDirect});
  ASSERT_TRUE(g.set_stiffness(3.36e6, 332.8));  // identified: k_x +20 %, k_i -20 %
  const double x = 1.3e-6;
  EXPECT_NEAR(3.36e6 * x + 332.8 * g.step(x, 0.0, 1257.0), 0.0, 1e-12);
  EXPECT_FALSE(g.set_stiffness(3e6, 0.0));
  EXPECT_FALSE(g.set_stiffness(NAN, 400.0));
  EXPECT_EQ(g.params().k_i_N_A, 332.8);  // unchanged by the refused ones
}

// The synchronous force error's envelope over [t0, t1), with an ideal current loop one sample
// behind the target (i = the previous target): f = k_x x + k_i i.
struct IdealLoop {
  StiffnessCompensation g;
  double i = 0.0;
  long n = 0;              // sample index: the time base has no rounding drift between calls
  double law_error = 0.0;  // envelope of k_x x_k + k_i i_{k-1}: what the law drives to zero
  double envelope(double omega, double t0, double t1) {
    double peak = 0.0;
    law_error = 0.0;
    for (; static_cast<double>(n) * kTs < t1 - 0.5 * kTs; ++n) {
      const double t = static_cast<double>(n) * kTs;
      const double x = 1.3e-6 * std::cos(omega * t);
      const double target = g.step(x, i, omega);
      if (t >= t0 - 0.5 * kTs) {
        peak = std::max(peak, std::abs(2.8e6 * x + 416.0 * target));
        law_error = std::max(law_error, std::abs(2.8e6 * x + 416.0 * i));
      }
      i = target;
    }
    return peak;
  }
};

TEST(StiffnessCompensation, ResonantFormConvergesAtHalfItsRate) {
  const double eps1 = 40.0;
  IdealLoop loop{
      StiffnessCompensation({kTs, 2.8e6, 416.0, eps1, StiffnessCompensationForm::kResonant})};
  const double omega = 2.0 * std::numbers::pi * 200.0;
  const double f0 = 2.8e6 * 1.3e-6;
  (void)loop.envelope(omega, 0.0, 0.02);
  const double a = loop.envelope(omega, 0.02, 0.025);
  (void)loop.envelope(omega, 0.025, 0.1);
  const double b = loop.envelope(omega, 0.1, 0.105);
  // With i = target the loop is s^2 + eps1 s + Omega^2: the envelope decays as e^{-eps1 t / 2}.
  EXPECT_NEAR(std::log(a / b) / 0.08, eps1 / 2.0, 0.15 * eps1 / 2.0);
  EXPECT_LT(a, f0);
  // The law drives the force seen with the current it was given to zero; the force with the
  // current it asks for next is off by the test loop's own sample of delay, |1 - e^{j W Ts}|.
  (void)loop.envelope(omega, 0.105, 1.0);
  const double with_target = loop.envelope(omega, 1.0, 1.005);
  EXPECT_LT(loop.law_error, 1e-6 * f0);
  EXPECT_NEAR(with_target, std::abs(1.0 - std::polar(1.0, omega * kTs)) * f0, 0.01 * f0);
}

TEST(StiffnessCompensation, RejectsNonFiniteInput) {
  StiffnessCompensation g({kTs, 2.8e6, 416.0, 1.0, StiffnessCompensationForm::kDirect});
  const double held = g.step(1e-6, 0.0, 1000.0);
  EXPECT_EQ(g.step(std::nan(""), 0.0, 1000.0), held);
  EXPECT_EQ(g.rejected(), 1u);
}

TEST(StiffnessCompensation, ParameterProblemsAreNamed) {
  EXPECT_FALSE(stiffness_compensation_problem({kTs, 2.8e6, 0.0, 1.0}).empty());
  EXPECT_FALSE(stiffness_compensation_problem({kTs, 2.8e6, 416.0, -1.0}).empty());
  EXPECT_FALSE(
      stiffness_compensation_problem({kTs, 2.8e6, 416.0, 1e4, StiffnessCompensationForm::kResonant})
          .empty());
  EXPECT_THROW(StiffnessCompensation({0.0, 2.8e6, 416.0, 1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace ambd::control
