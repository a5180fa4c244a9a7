#include "control/design/frequency_response.hpp"

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;
const cd kJ{0.0, 1.0};

TEST(Decibel, OneDefinitionReOneUnit) {
  EXPECT_DOUBLE_EQ(db(1.0), 0.0);
  EXPECT_DOUBLE_EQ(db(10.0), 20.0);
  EXPECT_NEAR(db(0.5), -6.0205999132796239, 1e-13);
  EXPECT_NEAR(from_db(db(0.237)), 0.237, 1e-15);
  EXPECT_TRUE(std::isinf(db(0.0)));
  EXPECT_TRUE(std::isnan(db(-1.0)));
}

TEST(Sensitivity, SensitivityAndComplementaryAddToOne) {
  const cd l{-0.3, 1.7};
  EXPECT_NEAR(std::abs(sensitivity(l) + complementary_sensitivity(l) - 1.0), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(sensitivity(l) * (1.0 + l) - 1.0), 0.0, 1e-15);
}

/// L = wn^2 / (s (s + 2 zeta wn)): the closed loop is the standard second-order system.
LoopGain second_order_loop(double wn, double zeta) {
  return [=](double w) {
    const cd s = kJ * w;
    return wn * wn / (s * (s + 2.0 * zeta * wn));
  };
}

struct SecondOrderFigures {
  double crossover, phase_margin_deg, peak_s, peak_omega;
};

/// Closed forms: |L| = 1 at w^2 = wn^2 (sqrt(4 zeta^4 + 1) - 2 zeta^2); PM = atan(2 zeta wn /
/// wc); |S|^2 = x (x + c) / ((1 - x)^2 + c x) with x = (w / wn)^2, c = 4 zeta^2, which is
/// largest where x^2 - x - c / 2 = 0.
SecondOrderFigures second_order_figures(double wn, double zeta) {
  const double z2 = zeta * zeta;
  const double wc = wn * std::sqrt(std::sqrt(4.0 * z2 * z2 + 1.0) - 2.0 * z2);
  const double c = 4.0 * z2;
  const double x = 0.5 * (1.0 + std::sqrt(1.0 + 2.0 * c));
  const double ms = std::sqrt(x * (x + c) / ((1.0 - x) * (1.0 - x) + c * x));
  return {wc, std::atan(2.0 * zeta * wn / wc) * kDeg, ms, wn * std::sqrt(x)};
}

TEST(LoopFigures, SecondOrderLoopMatchesClosedFormsAndIsoZones) {
  const double wn = 2.0 * kPi * 150.0;
  struct Case {
    double zeta;
    IsoZone zone;
  };
  // Peak |S|: 0.5 -> 3.7 dB, 0.15 -> 10.9 dB, 0.12 -> 12.7 dB, 0.1 -> 14.2 dB.
  for (const Case& c : {Case{0.5, IsoZone::kA}, Case{0.15, IsoZone::kB}, Case{0.12, IsoZone::kC},
                        Case{0.1, IsoZone::kD}}) {
    const SecondOrderFigures ref = second_order_figures(wn, c.zeta);
    const LoopFigures f = loop_figures(second_order_loop(wn, c.zeta), 1.0, 1e5);
    ASSERT_TRUE(f.has_crossover);
    EXPECT_NEAR(f.crossover_rad_s / ref.crossover - 1.0, 0.0, 1e-12) << c.zeta;
    EXPECT_NEAR(f.crossover_hz, ref.crossover / (2.0 * kPi), 1e-9);
    EXPECT_NEAR(f.phase_margin_deg, ref.phase_margin_deg, 1e-9) << c.zeta;
    EXPECT_NEAR(f.peak_sensitivity / ref.peak_s - 1.0, 0.0, 1e-12) << c.zeta;
    EXPECT_NEAR(f.peak_sensitivity_db, db(ref.peak_s), 1e-10);
    EXPECT_NEAR(f.peak_sensitivity_rad_s / ref.peak_omega - 1.0, 0.0, 1e-7) << c.zeta;
    EXPECT_FALSE(f.peak_at_range_end);
    EXPECT_EQ(f.sensitivity_zone, c.zone) << c.zeta << ": " << f.peak_sensitivity_db << " dB";
    // The phase only tends to -180 deg: no crossing, no finite gain margin.
    EXPECT_TRUE(f.phase_crossings.empty());
    EXPECT_FALSE(f.lower_gain_margin.has_value());
    EXPECT_FALSE(f.upper_gain_margin.has_value());
  }
}

TEST(LoopFigures, ResultDoesNotDependOnTheGrid) {
  const LoopGain loop = second_order_loop(2.0 * kPi * 150.0, 0.12);
  const LoopFigures fine = loop_figures(loop, 1.0, 1e5, 20000);
  const LoopFigures coarse = loop_figures(loop, 1.0, 1e5, 80);  // 15 % steps
  EXPECT_NEAR(coarse.crossover_rad_s / fine.crossover_rad_s - 1.0, 0.0, 1e-13);
  EXPECT_NEAR(coarse.phase_margin_deg, fine.phase_margin_deg, 1e-10);
  EXPECT_NEAR(coarse.peak_sensitivity / fine.peak_sensitivity - 1.0, 0.0, 1e-13);
  EXPECT_NEAR(coarse.peak_sensitivity_rad_s / fine.peak_sensitivity_rad_s - 1.0, 0.0, 1e-7);
}

TEST(LoopFigures, SharpPeakBetweenGridPointsIsFound) {
  // zeta = 0.01: the |S| hump is ~2 % wide, the grid steps 2.9 %.
  const double wn = 2.0 * kPi * 150.0;
  const SecondOrderFigures ref = second_order_figures(wn, 0.01);
  const LoopFigures f = loop_figures(second_order_loop(wn, 0.01), 1.0, 1e5, 400);
  EXPECT_NEAR(f.peak_sensitivity / ref.peak_s - 1.0, 0.0, 1e-12);
  EXPECT_NEAR(f.peak_sensitivity_rad_s / ref.peak_omega - 1.0, 0.0, 1e-7);
}

/// L = k / (s + 1)^3: the phase is -180 deg at w = sqrt(3), where |L| = k / 8.
TEST(LoopFigures, ThirdOrderLagHasItsClosedFormGainAndPhaseMargins) {
  for (const double k : {2.0, 4.0, 6.0}) {
    const LoopFigures f =
        loop_figures([k](double w) { return k / std::pow(kJ * w + 1.0, 3); }, 1e-3, 1e3);
    const double wc = std::sqrt(std::pow(k, 2.0 / 3.0) - 1.0);
    ASSERT_TRUE(f.has_crossover);
    EXPECT_NEAR(f.crossover_rad_s / wc - 1.0, 0.0, 1e-12) << k;
    EXPECT_NEAR(f.phase_margin_deg, 180.0 - 3.0 * std::atan(wc) * kDeg, 1e-9) << k;
    ASSERT_EQ(f.phase_crossings.size(), 1u);
    ASSERT_TRUE(f.upper_gain_margin.has_value());
    EXPECT_FALSE(f.lower_gain_margin.has_value());
    EXPECT_NEAR(f.upper_gain_margin->omega_rad_s / std::sqrt(3.0) - 1.0, 0.0, 1e-12);
    EXPECT_NEAR(f.upper_gain_margin->frequency_hz, std::sqrt(3.0) / (2.0 * kPi), 1e-12);
    EXPECT_NEAR(f.upper_gain_margin->factor, 8.0 / k, 1e-12 * 8.0 / k);
    EXPECT_NEAR(f.upper_gain_margin->db, db(8.0 / k), 1e-10);
  }
  // Past k = 8 the loop is unstable: the phase margin turns negative and the one crossing is
  // now a factor below 1 (the gain must fall to reach the stability boundary).
  const LoopFigures f =
      loop_figures([](double w) { return 10.0 / std::pow(kJ * w + 1.0, 3); }, 1e-3, 1e3);
  const double wc = std::sqrt(std::pow(10.0, 2.0 / 3.0) - 1.0);
  EXPECT_NEAR(f.phase_margin_deg, 180.0 - 3.0 * std::atan(wc) * kDeg, 1e-9);
  EXPECT_LT(f.phase_margin_deg, 0.0);
  ASSERT_TRUE(f.lower_gain_margin.has_value());
  EXPECT_NEAR(f.lower_gain_margin->factor, 0.8, 1e-12);
  EXPECT_FALSE(f.upper_gain_margin.has_value());
}

/// L = K e^{-s tau} / s: crossover K, PM = 90 deg - K tau, phase -180 deg (mod 360) at
/// w = (4m + 1) pi / (2 tau), where the factor is w / K.
TEST(LoopFigures, IntegratorWithPureDelay) {
  const double gain = 100.0;
  const double tau = 5e-3;
  const LoopGain loop = [=](double w) { return gain * std::exp(-kJ * w * tau) / (kJ * w); };
  const LoopFigures f = loop_figures(loop, 1.0, 3000.0);
  ASSERT_TRUE(f.has_crossover);
  EXPECT_NEAR(f.crossover_rad_s / gain - 1.0, 0.0, 1e-12);
  EXPECT_NEAR(f.phase_margin_deg, 90.0 - gain * tau * kDeg, 1e-9);
  // Im L also changes sign where L is positive real (3 pi / (2 tau), ...): not crossings.
  ASSERT_EQ(f.phase_crossings.size(), 3u);
  for (std::size_t m = 0; m < 3; ++m) {
    const double w = (4.0 * static_cast<double>(m) + 1.0) * kPi / (2.0 * tau);
    EXPECT_NEAR(f.phase_crossings[m].omega_rad_s / w - 1.0, 0.0, 1e-12) << m;
    EXPECT_NEAR(f.phase_crossings[m].factor / (w / gain) - 1.0, 0.0, 1e-12) << m;
  }
  ASSERT_TRUE(f.upper_gain_margin.has_value());
  EXPECT_NEAR(f.upper_gain_margin->db, db(kPi / (2.0 * gain * tau)), 1e-10);
  EXPECT_FALSE(f.lower_gain_margin.has_value());

  // Peak |S| against a brute-force scan 100x finer around it (quadratic: ~1e-11 there).
  double brute = 0.0;
  const double w0 = f.peak_sensitivity_rad_s;
  for (int i = -50000; i <= 50000; ++i) {
    brute = std::max(brute, std::abs(sensitivity(loop(w0 * std::exp(1e-7 * i)))));
  }
  EXPECT_GE(f.peak_sensitivity, brute * (1.0 - 1e-14));
  EXPECT_NEAR(f.peak_sensitivity / brute - 1.0, 0.0, 1e-12);
}

/// PID-like control of an open-loop unstable plant: L = K (1 + Td s)(s + ki) / (s (s^2 - a^2)).
/// On s = j w the plant is -1 / (w^2 + a^2), so arg L = 90 deg + atan(w Td) + atan(w / ki):
/// it passes 180 deg once, where w^2 Td / ki = 1, with |L| > 1 there: a lower gain margin.
TEST(LoopFigures, UnstablePlantHasALowerGainMargin) {
  const double a = 328.3;  // the AMB's negative-stiffness pole, sqrt(kx / m) [rad/s]
  const double td = 2.33e-3;
  const double ki = 10.0;
  const double k = 4.4e5;
  auto magnitude = [=](double w) {
    return k * std::hypot(1.0, w * td) * std::hypot(w, ki) / (w * (w * w + a * a));
  };
  const LoopGain loop = [=](double w) {
    const cd s = kJ * w;
    return k * (1.0 + td * s) * (s + ki) / (s * (s * s - a * a));
  };
  const LoopFigures f = loop_figures(loop, 1.0, 1e5);
  const double w_pc = std::sqrt(ki / td);
  ASSERT_EQ(f.phase_crossings.size(), 1u);
  ASSERT_TRUE(f.lower_gain_margin.has_value());
  EXPECT_FALSE(f.upper_gain_margin.has_value());
  EXPECT_NEAR(f.lower_gain_margin->omega_rad_s / w_pc - 1.0, 0.0, 1e-12);
  EXPECT_NEAR(f.lower_gain_margin->factor * magnitude(w_pc), 1.0, 1e-12);
  EXPECT_LT(f.lower_gain_margin->db, 0.0);
  // Crossover: |L| = 1 there, and |L| stays below 1 above it.
  ASSERT_TRUE(f.has_crossover);
  EXPECT_NEAR(magnitude(f.crossover_rad_s), 1.0, 1e-12);
  for (double w = 1.01 * f.crossover_rad_s; w < 1e5; w *= 1.1) EXPECT_LT(magnitude(w), 1.0);
  const double wc = f.crossover_rad_s;
  const double arg_l = 0.5 * kPi + std::atan(wc * td) + std::atan(wc / ki);
  EXPECT_NEAR(f.phase_margin_deg, arg_l * kDeg - 180.0, 1e-9);
  std::printf("[loop] unstable plant: crossover %.1f rad/s, PM %.2f deg, lower GM %.2f dB\n", wc,
              f.phase_margin_deg, f.lower_gain_margin->db);
}

/// Cross-check with the Python reference (model-check/amb000_loop.txt, "PID loop, continuous"):
/// the continuous reading of paper 000's PID loop. Its figures are read off a 6000-point
/// grid and printed to 3-4 digits, so the tolerances are theirs, not ours.
TEST(LoopFigures, MatchesTheReferenceModelCheckOfPaper000ContinuousPidLoop) {
  const double ts = 1e-4;
  const double kp = 1.5, ki = 0.001, kd = 35.0, alpha = 0.005;
  const double k_as = 1e4 * 4.0, kw = 0.5, ww = 3640.0;
  const double m = 25.98, kx = 2.8e6, k_i = 416.0;
  const double tau = -ts / std::log(alpha);
  const LoopGain loop = [=](double w) {
    const cd s = kJ * w;
    const cd pid = kp + ki / (ts * s) + kd * ts * s / (1.0 + tau * s);
    return k_as * pid * (kw * ww / (s + ww)) * (k_i / (m * s * s - kx));
  };
  const LoopFigures f = loop_figures(loop, 1.0, kPi / ts * 0.999);
  ASSERT_TRUE(f.has_crossover);
  EXPECT_NEAR(f.crossover_rad_s, 1064.0, 1.0);
  EXPECT_NEAR(f.phase_margin_deg, 50.7, 0.06);
  EXPECT_NEAR(f.peak_sensitivity, 1.32, 0.006);
  EXPECT_NEAR(f.peak_sensitivity_db, 2.4, 0.06);
  EXPECT_NEAR(f.peak_sensitivity_rad_s, 1883.0, 1883.0 * 0.005);
  EXPECT_EQ(f.sensitivity_zone, IsoZone::kA);
  ASSERT_TRUE(f.lower_gain_margin.has_value());
  EXPECT_NEAR(f.lower_gain_margin->omega_rad_s, 57.0, 0.6);
  EXPECT_NEAR(f.lower_gain_margin->db, -12.7, 0.06);
  ASSERT_TRUE(f.upper_gain_margin.has_value());
  // The reference prints the grid point just below the crossing (0.17 % steps).
  EXPECT_GE(f.upper_gain_margin->omega_rad_s, 12970.0 - 0.5);
  EXPECT_LE(f.upper_gain_margin->omega_rad_s, 12970.0 * 1.0018 + 0.5);
  EXPECT_NEAR(f.upper_gain_margin->db, 32.8, 0.06);
  std::printf(
      "[loop] paper 000 continuous PID: wc %.2f rad/s, PM %.3f deg, Ms %.4f (%.3f dB) at %.1f "
      "rad/s, GM %.3f dB at %.2f rad/s, %.3f dB at %.1f rad/s\n",
      f.crossover_rad_s, f.phase_margin_deg, f.peak_sensitivity, f.peak_sensitivity_db,
      f.peak_sensitivity_rad_s, f.lower_gain_margin->db, f.lower_gain_margin->omega_rad_s,
      f.upper_gain_margin->db, f.upper_gain_margin->omega_rad_s);
}

TEST(LoopFigures, PeakAtTheEndOfTheRangeIsFlagged) {
  // |S| = |s + 1| / |s + 2| rises towards 1 at high frequency: the peak is the upper end.
  const LoopFigures f = loop_figures([](double w) { return 1.0 / (kJ * w + 1.0); }, 0.1, 10.0);
  EXPECT_TRUE(f.peak_at_range_end);
  EXPECT_NEAR(f.peak_sensitivity_rad_s, 10.0, 1e-6);
  EXPECT_NEAR(f.peak_sensitivity, std::abs(sensitivity(1.0 / (kJ * 10.0 + 1.0))), 1e-12);
  EXPECT_FALSE(f.has_crossover);  // |L| < 1 everywhere in the range
  EXPECT_TRUE(std::isnan(f.crossover_rad_s));
  EXPECT_TRUE(std::isnan(f.phase_margin_deg));
}

TEST(LoopFigures, RejectsBadRangesAndNonFiniteLoopGains) {
  const LoopGain loop = second_order_loop(100.0, 0.5);
  EXPECT_THROW((void)loop_figures(loop, 0.0, 10.0), std::invalid_argument);
  EXPECT_THROW((void)loop_figures(loop, 10.0, 1.0), std::invalid_argument);
  EXPECT_THROW((void)loop_figures(loop, 1.0, INFINITY), std::invalid_argument);
  EXPECT_THROW((void)loop_figures(loop, 1.0, 10.0, 2), std::invalid_argument);
  EXPECT_THROW((void)loop_figures(
                   [](double w) {
                     return w > 5.0 ? cd{NAN, 0.0} : cd{1.0, 0.0};
                   },
                   1.0, 10.0),
               std::domain_error);
}

TEST(LoopFigures, LogGridHasExactEndsAndEqualRatios) {
  const auto grid = log_frequency_grid(2.0, 2000.0, 4);
  ASSERT_EQ(grid.size(), 4u);
  EXPECT_EQ(grid.front(), 2.0);
  EXPECT_EQ(grid.back(), 2000.0);
  EXPECT_NEAR(grid[1], 20.0, 1e-12);
  EXPECT_NEAR(grid[2], 200.0, 1e-10);
}

}  // namespace
}  // namespace ambd::control
