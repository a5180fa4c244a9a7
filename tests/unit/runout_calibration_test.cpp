// Runout table and slow-roll estimator: the table reproduces the plant's runout form, and the
// estimator converges at its design rate onto the runout, with the ripple of orders it does not
// calibrate removed by the revolution average.
#include "control/controllers/runout_calibration.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;
constexpr double kPi = std::numbers::pi;

TEST(RunoutTable, EvaluatesThePlantsSineForm) {
  const std::array<int, 3> orders{1, 3, 5};
  RunoutTable t(2, orders);
  EXPECT_FALSE(t.valid());
  ASSERT_TRUE(t.set_sine(0, 0, 0.2e-6, 0.0));
  ASSERT_TRUE(t.set_sine(0, 1, 0.157e-6, 0.4));
  ASSERT_TRUE(t.set_sine(1, 2, 0.09e-6, -1.2));
  for (double phi : {0.0, 0.7, 2.0, 5.5}) {
    AxisArray r;
    t.evaluate(phi, r);
    EXPECT_NEAR(r[0], 0.2e-6 * std::sin(phi) + 0.157e-6 * std::sin(3 * phi + 0.4), 1e-18);
    EXPECT_NEAR(r[1], 0.09e-6 * std::sin(5 * phi - 1.2), 1e-18);
    EXPECT_EQ(r[2], 0.0);
  }
  EXPECT_NEAR(t.amplitude_m(0, 1), 0.157e-6, 1e-20);
  EXPECT_NEAR(t.sine_phase_rad(0, 1), 0.4, 1e-12);
  EXPECT_EQ(t.index_of(5), 2u);
  EXPECT_EQ(t.index_of(7), 3u);
}

TEST(RunoutTable, RejectsBadLayouts) {
  const std::array<int, 2> repeated{1, 1};
  EXPECT_THROW(RunoutTable(2, repeated), std::invalid_argument);
  const std::array<int, 1> zero{0};
  EXPECT_THROW(RunoutTable(2, zero), std::invalid_argument);
  const std::array<int, 1> one{1};
  EXPECT_THROW(RunoutTable(5, one), std::invalid_argument);
  RunoutTable t(2, one);
  EXPECT_FALSE(t.set_coefficient(2, 0, {1.0, 0.0}));
  EXPECT_FALSE(t.set_coefficient(0, 0, {std::nan(""), 0.0}));
}

// Open loop (the sensed signal is the runout itself, S = 1): the estimate's error decays as
// e^{-eps t}.
TEST(RunoutEstimator, ConvergesAtItsDesignRateOpenLoop) {
  const std::array<int, 1> orders{1};
  const RunoutTable layout(1, orders);
  RunoutEstimator est({kTs, 20.0, 0.0}, layout);
  // 50 Hz: the double-frequency ripple of a real signal (2 Omega = 628 rad/s) is far from eps.
  const double speed = 50.0;
  AxisArray x{}, blind{};
  auto run_to = [&](double t_end, double& t) {
    for (; t < t_end; t += kTs) {
      const double phi = std::fmod(2.0 * kPi * speed * t, 2.0 * kPi);
      x[0] = 0.2e-6 * std::sin(phi);
      est.step(phi, x, blind);
    }
  };
  double t = 0.0;
  run_to(0.05, t);
  const double e1 = std::abs(est.estimate().coefficient(0, 0) - std::polar(0.2e-6, -kPi / 2));
  run_to(0.15, t);
  const double e2 = std::abs(est.estimate().coefficient(0, 0) - std::polar(0.2e-6, -kPi / 2));
  // Averaged over the double-frequency ripple of a real signal, the rate is eps = 20 /s.
  EXPECT_NEAR(std::log(e1 / e2) / 0.1, 20.0, 1.0);
  run_to(1.0, t);
  EXPECT_NEAR(est.revolution_average().amplitude_m(0, 0), 0.2e-6, 1e-12);
  EXPECT_NEAR(est.revolution_average().sine_phase_rad(0, 0), 0.0, 1e-5);
  EXPECT_GE(est.revolutions(), 49u);
  EXPECT_NEAR(blind[0], 0.0, 1e-10);  // what the PID would see: the runout removed
}

TEST(RunoutEstimator, RevolutionAverageRemovesTheRippleOfUncalibratedOrders) {
  const std::array<int, 1> orders{1};
  const RunoutTable layout(1, orders);
  RunoutEstimator est({kTs, 20.0, 0.0}, layout);
  const double speed = 10.0;
  AxisArray x{}, blind{};
  double worst_instant = 0.0;
  for (double t = 0.0; t < 3.0; t += kTs) {
    const double phi = std::fmod(2.0 * kPi * speed * t, 2.0 * kPi);
    x[0] = 0.2e-6 * std::sin(phi) + 0.157e-6 * std::sin(3 * phi);
    est.step(phi, x, blind);
    if (t > 2.0) {
      worst_instant = std::max(worst_instant, std::abs(est.estimate().amplitude_m(0, 0) - 0.2e-6));
    }
  }
  // The 3x content makes the instantaneous estimate ripple at 2x and 4x by a few percent ...
  EXPECT_GT(worst_instant, 0.01 * 0.2e-6);
  // ... and the average over the last whole revolution removes it.
  EXPECT_NEAR(est.revolution_average().amplitude_m(0, 0), 0.2e-6, 2e-4 * 0.2e-6);
  EXPECT_NEAR(est.revolution_average().sine_phase_rad(0, 0), 0.0, 1e-3);
}

TEST(RunoutEstimator, PassesNonFiniteSamplesWithoutLearningThem) {
  const std::array<int, 1> orders{1};
  RunoutEstimator est({kTs, 20.0, 0.0}, RunoutTable(2, orders));
  AxisArray x{}, blind{};
  x[0] = std::nan("");
  x[1] = 1e-6;
  est.step(0.3, x, blind);
  EXPECT_TRUE(std::isnan(blind[0]));
  EXPECT_EQ(est.estimate().coefficient(0, 0), std::complex<double>(0.0, 0.0));
  EXPECT_NE(est.estimate().coefficient(1, 0), std::complex<double>(0.0, 0.0));
  EXPECT_FALSE(runout_estimator_problem({kTs, 1e4, 0.0}).empty());
}

}  // namespace
}  // namespace ambd::control
