// The plug-in repetitive controller against analytic results: its compensator is the Tustin
// image of G1' G2^2 Q with the lead, its DC block leaves no DC, and in a loop each harmonic
// shrinks per revolution by exactly the contraction |a_f + C(w) S0(w)| it predicts, at whole and
// fractional numbers of samples per revolution.
#include "control/controllers/repetitive_controller.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;
constexpr double kPi = std::numbers::pi;

std::complex<double> tustin_s(double w) {
  const std::complex<double> z = std::polar(1.0, w * kTs);
  return (2.0 / kTs) * (z - 1.0) / (z + 1.0);
}

TEST(RepetitiveController, CompensatorIsTheTustinImageOfTheDesign) {
  RepetitiveControllerParams p;
  p.gain_A_per_A = 0.01;
  p.lead_samples = 4.5;
  p.q_corner_rad_s = 4e4;
  p.q_order = 2;
  const RepetitiveController rc(p);
  for (double w : {10.0, 1257.0, 3770.0, 6283.0, 20000.0}) {
    const std::complex<double> s = tustin_s(w);
    const std::complex<double> g1 =
        s * (s + 1.0) / ((s + p.dc_block_rad_s) * (s + p.dc_block_rad_s));
    const std::complex<double> g2 = (s / 500.0 + 1.0) / (s / 1e4 + 1.0);
    const std::complex<double> q = 4e4 / (s + 4e4);
    const std::complex<double> expected =
        0.01 * g1 * g2 * g2 * q * q * std::polar(1.0, w * 4.5 * kTs);
    EXPECT_LT(std::abs(rc.compensator_response(w) - expected), 1e-9 * std::abs(expected)) << w;
  }
  // At the harmonics G1' is the paper's (s + 1)/s to a fraction of a degree.
  const std::complex<double> s = std::complex<double>(0.0, 1257.0);
  const std::complex<double> ratio =
      (s * (s + 1.0) / ((s + p.dc_block_rad_s) * (s + p.dc_block_rad_s))) / ((s + 1.0) / s);
  EXPECT_LT(std::abs(std::arg(ratio)) * 180.0 / kPi, 0.6);
}

TEST(RepetitiveController, BlocksDcAtItsInput) {
  RepetitiveControllerParams p;
  p.forgetting = 0.999;
  RepetitiveController rc(p);
  const double speed = 200.0;
  for (int k = 0; k < 50000; ++k) rc.observe(0.6);  // the rotor's weight, 5 s before the start
  rc.start();
  double peak = 0.0;
  for (int k = 0; k < 50000; ++k) {
    const double angle = std::fmod(2.0 * kPi * speed * k * kTs, 2.0 * kPi);
    peak = std::max(peak, std::abs(rc.step(angle, speed, 0.6)));
  }
  EXPECT_LT(peak, 1e-9);
}

TEST(RepetitiveController, MemoryDoesNotAccumulateDc) {
  // With the input's DC block out of the way (a corner far below the test's 5 s), a constant
  // error reaches the memory. Its DC tooth is emptied every revolution, so the memory holds one
  // revolution's worth (0.6 A), not 0.6 / (1 - a_f) = 600 A.
  RepetitiveControllerParams p;
  p.forgetting = 0.999;
  p.dc_block_rad_s = 1e-4;
  p.g1_zero_rad_s = 1e-4;
  RepetitiveController rc(p);
  const double speed = 200.0;
  double u = 0.0;
  for (int k = 0; k < 50000; ++k) {
    const double angle = std::fmod(2.0 * kPi * speed * k * kTs, 2.0 * kPi);
    u = rc.step(angle, speed, 0.6);
  }
  EXPECT_LT(std::abs(u), 1.05 * p.gain_A_per_A * 0.6);
  EXPECT_GT(std::abs(u), 0.9 * p.gain_A_per_A * 0.6);
}

// The loop i_k = d_k - g u_{k-1}: S0(z) = -g z^-1. A harmonic disturbance d at order h is
// reduced each revolution by the contraction the class predicts.
struct LoopRun {
  std::vector<double> per_rev_amplitude;  // of the error at order h, one value per revolution
};

LoopRun run_loop(const RepetitiveControllerParams& p, double speed_hz, int order, int revolutions,
                 double g) {
  RepetitiveController rc(p);
  LoopRun out;
  const double omega = 2.0 * kPi * speed_hz;
  const double samples_per_rev = 1.0 / (speed_hz * kTs);
  double u_prev = 0.0;
  std::complex<double> acc = 0.0;
  double next_rev = samples_per_rev;
  int count = 0;
  for (int k = 0; k < static_cast<int>(revolutions * samples_per_rev); ++k) {
    const double t = k * kTs;
    const double phase = omega * t;
    const double d = 0.01 * std::cos(order * phase + 0.3);
    const double i = d - g * u_prev;
    u_prev = rc.step(std::fmod(phase, 2.0 * kPi), speed_hz, i);
    acc += i * std::polar(1.0, -order * phase);
    ++count;
    if (k + 1 >= next_rev) {
      out.per_rev_amplitude.push_back(2.0 * std::abs(acc) / count);
      acc = 0.0;
      count = 0;
      next_rev += samples_per_rev;
    }
  }
  return out;
}

void expect_predicted_contraction(double speed_hz, int order) {
  RepetitiveControllerParams p;
  p.gain_A_per_A = 0.05;
  p.lead_samples = 1.0;  // compensates the loop's one sample of delay
  p.q_order = 0;
  p.g2_order = 0;
  p.forgetting = 0.99999;  // keeps the steady-state floor far below the decaying mode
  p.reset_speed_jump_fraction = 0.0;
  const double g = 1.0;
  const LoopRun r = run_loop(p, speed_hz, order, 60, g);
  const double w = 2.0 * kPi * speed_hz * order;
  const RepetitiveController rc(p);
  const std::complex<double> s0 = -g * std::polar(1.0, -w * kTs);
  const double rho = rc.contraction(w, s0);
  ASSERT_LT(rho, 1.0);
  // Over revolutions 10..40 (after the start, above the floor) the measured ratio matches.
  const double measured = std::pow(r.per_rev_amplitude[40] / r.per_rev_amplitude[10], 1.0 / 30.0);
  EXPECT_NEAR(measured, rho, 2e-3) << speed_hz << " Hz, order " << order;
}

TEST(RepetitiveController, ContractsEachHarmonicAsPredictedAtWholeSamplesPerRevolution) {
  expect_predicted_contraction(200.0, 1);  // 50 samples per revolution
  expect_predicted_contraction(200.0, 3);
  expect_predicted_contraction(200.0, 5);
}

TEST(RepetitiveController, ContractsEachHarmonicAsPredictedAtFractionalSamplesPerRevolution) {
  // 230 Hz: 43.48 samples per revolution, where a rounded delay line gives no suppression.
  expect_predicted_contraction(230.0, 1);
  expect_predicted_contraction(230.0, 3);
  expect_predicted_contraction(230.0, 5);
}

TEST(RepetitiveController, ResidualIsTheForgettingFloor) {
  RepetitiveControllerParams p;
  p.gain_A_per_A = 0.2;
  p.lead_samples = 1.0;
  p.q_order = 0;
  p.g2_order = 0;
  p.forgetting = 0.999;
  const LoopRun r = run_loop(p, 230.0, 3, 200, 1.0);
  // Steady state: e/d = (1 - a_f) / (1 - a_f - X), X = C S0 at the harmonic.
  const double w = 2.0 * kPi * 230.0 * 3;
  const RepetitiveController rc(p);
  const std::complex<double> x = rc.compensator_response(w) * -std::polar(1.0, -w * kTs);
  const double floor = 0.01 * std::abs((1.0 - 0.999) / (1.0 - 0.999 - x));
  EXPECT_NEAR(r.per_rev_amplitude.back(), floor, 0.1 * floor);
}

TEST(RepetitiveController, ResetsOnASpeedJumpButNotOnARamp) {
  RepetitiveControllerParams p;
  p.reset_speed_jump_fraction = 0.1;
  RepetitiveController rc(p);
  double angle = 0.0;
  double speed = 200.0;
  for (int k = 0; k < 20000; ++k) {  // a ramp of 1 % per revolution: 200 -> 250 Hz
    speed = std::min(250.0, speed * (1.0 + 0.01 * speed * kTs));
    angle = std::fmod(angle + 2.0 * kPi * speed * kTs, 2.0 * kPi);
    (void)rc.step(angle, speed, 0.01 * std::sin(3.0 * angle));
  }
  EXPECT_EQ(rc.speed_resets(), 0u);
  EXPECT_NE(rc.output_A(), 0.0);
  speed = 300.0;  // +20 % at once
  angle = std::fmod(angle + 2.0 * kPi * speed * kTs, 2.0 * kPi);
  const double u = rc.step(angle, speed, 0.01 * std::sin(3.0 * angle));
  EXPECT_EQ(rc.speed_resets(), 1u);
  EXPECT_EQ(u, 0.0);  // the memory restarted: nothing to play back yet
}

TEST(RepetitiveController, IsOffBelowItsMinimumSpeed) {
  RepetitiveControllerParams p;
  p.min_speed_hz = 5.0;
  RepetitiveController rc(p);
  double angle = 0.0;
  for (int k = 0; k < 10000; ++k) {
    angle = std::fmod(angle + 2.0 * kPi * 4.0 * kTs, 2.0 * kPi);
    EXPECT_EQ(rc.step(angle, 4.0, 0.01 * std::sin(angle)), 0.0);
  }
}

TEST(RepetitiveController, RejectsNonFiniteInputAndKeepsItsOutput) {
  RepetitiveController rc(RepetitiveControllerParams{});
  double angle = 0.0;
  for (int k = 0; k < 500; ++k) {
    angle = std::fmod(angle + 2.0 * kPi * 200.0 * kTs, 2.0 * kPi);
    (void)rc.step(angle, 200.0, 0.01 * std::sin(3.0 * angle));
  }
  const double held = rc.output_A();
  EXPECT_EQ(rc.step(angle, 200.0, std::nan("")), held);
  EXPECT_EQ(rc.step(std::nan(""), 200.0, 0.0), held);
  EXPECT_EQ(rc.step(angle, std::numeric_limits<double>::infinity(), 0.0), held);
  EXPECT_EQ(rc.rejected(), 3u);
  EXPECT_TRUE(std::isfinite(rc.step(angle, 200.0, 0.0)));
}

TEST(RepetitiveController, OutputIsLimited) {
  RepetitiveControllerParams p;
  p.gain_A_per_A = 0.5;
  p.output_limit_A = 0.05;
  p.forgetting = 0.9999;
  RepetitiveController rc(p);
  double angle = 0.0;
  double peak = 0.0;
  for (int k = 0; k < 20000; ++k) {  // open loop: the memory grows without bound
    angle = std::fmod(angle + 2.0 * kPi * 200.0 * kTs, 2.0 * kPi);
    peak = std::max(peak, std::abs(rc.step(angle, 200.0, std::sin(angle))));
  }
  EXPECT_DOUBLE_EQ(peak, 0.05);
}

TEST(RepetitiveController, ParameterProblemsAreNamed) {
  RepetitiveControllerParams p;
  EXPECT_TRUE(repetitive_controller_problem(p).empty());
  p.forgetting = 1.0;
  EXPECT_FALSE(repetitive_controller_problem(p).empty());
  EXPECT_THROW(RepetitiveController{p}, std::invalid_argument);
  p = {};
  p.q_order = 3;
  EXPECT_FALSE(repetitive_controller_problem(p).empty());
  p = {};
  p.lead_samples = -1.0;
  EXPECT_FALSE(repetitive_controller_problem(p).empty());
  p = {};
  p.dc_block_rad_s = 0.0;
  EXPECT_FALSE(repetitive_controller_problem(p).empty());
}

}  // namespace
}  // namespace ambd::control
