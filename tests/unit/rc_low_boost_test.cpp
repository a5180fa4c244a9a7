// The repetitive controller's optional low-frequency shelf B = (s + b w_b)/(s + w_b): its
// implemented response is the Tustin image of B, every analysis sees it, and with b = 1 (the
// default) the controller is the one without the stage, bit for bit.
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "control/controllers/repetitive_controller.hpp"
#include "control/design/harmonic_loop_model.hpp"
#include "control/dsp/polynomial.hpp"
#include "control/dsp/second_order_sections.hpp"
#include "control/dsp/transfer_function.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;
constexpr double kPi = std::numbers::pi;

RepetitiveControllerParams shipped_like() {
  RepetitiveControllerParams p;
  p.gain_A_per_A = 0.0071;
  p.lead_samples = 4.5;
  p.forgetting = 0.9995;
  p.q_corner_rad_s = 4e4;
  p.q_order = 2;
  return p;
}

TEST(RcLowBoost, StageIsTheTustinShelf) {
  RepetitiveControllerParams p = shipped_like();
  const RepetitiveController plain(p);
  p.low_boost = 2.25;
  p.low_boost_corner_rad_s = 1000.0;
  const RepetitiveController boosted(p);
  for (double w : {10.0, 345.0, 1000.0, 1037.0, 2250.0, 6283.0, 25000.0}) {
    const std::complex<double> z = std::polar(1.0, w * kTs);
    const std::complex<double> s = (2.0 / kTs) * (z - 1.0) / (z + 1.0);
    const std::complex<double> b = (s + 2250.0) / (s + 1000.0);
    const std::complex<double> ratio =
        boosted.compensator_response(w) / plain.compensator_response(w);
    EXPECT_LT(std::abs(ratio - b), 1e-9 * std::abs(b)) << w;
  }
  // The designed shelf: gain b well below w_b, 1 well above b w_b, lag near 1 kHz.
  const auto ratio = [&](double w) {
    return boosted.compensator_response(w) / plain.compensator_response(w);
  };
  EXPECT_NEAR(std::abs(ratio(10.0)), 2.25, 1e-3);
  EXPECT_NEAR(std::abs(ratio(40000.0)), 1.0, 0.06);
  EXPECT_NEAR(std::arg(ratio(2.0 * kPi * 1000.0)) * 180.0 / kPi,
              (std::atan(6283.2 / 2250.0) - std::atan(6283.2 / 1000.0)) * 180.0 / kPi, 0.5);
  // One first-order factor more: G2^2 Q^2 B is fifth order, three sections.
  EXPECT_EQ(plain.output_stage().size(), 2u);
  EXPECT_EQ(boosted.output_stage().size(), 3u);
}

TEST(RcLowBoost, TheHarmonicLoopModelSeesTheStage) {
  RepetitiveControllerParams p = shipped_like();
  p.low_boost = 2.25;
  p.low_boost_corner_rad_s = 1000.0;
  const RepetitiveController rc(p);
  HarmonicDesign d;
  d.ts_s = kTs;
  d.rc_params = rc.params();
  d.rc_input = rc.input_stage().coefficients();
  for (std::size_t i = 0; i < rc.output_stage().size(); ++i) {
    d.rc_output.push_back(rc.output_stage().section(i).coefficients());
  }
  for (double w : {345.0, 1037.0, 6283.0}) {
    const std::complex<double> expected = rc.compensator_response(w) / p.gain_A_per_A;
    EXPECT_LT(std::abs(rc_compensator_unit_gain(d, w) - expected), 1e-12 * std::abs(expected));
  }
}

TEST(RcLowBoost, OffLeavesTheControllerBitForBit) {
  // low_boost = 1 is no stage at all, whatever the corner: the same sections and, stepped through
  // a harmonic error with speed changes, the same outputs to the last bit.
  const RepetitiveControllerParams p = shipped_like();
  RepetitiveControllerParams q = p;
  q.low_boost_corner_rad_s = 77.0;
  RepetitiveController a(p);
  RepetitiveController b(q);
  // The sections of G2^2 Q^2 alone, as the cascade was built before the stage existed.
  const std::vector<double> g2_num{1.0 / p.g2_zero_rad_s, 1.0};
  const std::vector<double> g2_den{1.0 / p.g2_pole_rad_s, 1.0};
  const std::vector<double> num =
      poly::multiply(poly::multiply(g2_num, g2_num), {p.q_corner_rad_s * p.q_corner_rad_s});
  const std::vector<double> den =
      poly::multiply(poly::multiply(g2_den, g2_den),
                     poly::multiply({1.0, p.q_corner_rad_s}, {1.0, p.q_corner_rad_s}));
  const std::vector<BiquadCoefficients> before =
      to_second_order_sections(tustin(ContinuousTf(num, den), kTs));
  ASSERT_EQ(a.output_stage().size(), before.size());
  for (std::size_t i = 0; i < before.size(); ++i) {
    const BiquadCoefficients& c = a.output_stage().section(i).coefficients();
    EXPECT_EQ(c.b0, before[i].b0);
    EXPECT_EQ(c.b1, before[i].b1);
    EXPECT_EQ(c.b2, before[i].b2);
    EXPECT_EQ(c.a1, before[i].a1);
    EXPECT_EQ(c.a2, before[i].a2);
  }
  ASSERT_EQ(a.output_stage().size(), b.output_stage().size());
  for (std::size_t i = 0; i < a.output_stage().size(); ++i) {
    const BiquadCoefficients& ca = a.output_stage().section(i).coefficients();
    const BiquadCoefficients& cb = b.output_stage().section(i).coefficients();
    EXPECT_EQ(ca.b0, cb.b0);
    EXPECT_EQ(ca.b1, cb.b1);
    EXPECT_EQ(ca.b2, cb.b2);
    EXPECT_EQ(ca.a1, cb.a1);
    EXPECT_EQ(ca.a2, cb.a2);
  }
  double angle = 0.0;
  int differing = 0;
  for (int k = 0; k < 20000; ++k) {
    const double speed = 50.0 + 20.0 * k * kTs;
    angle = std::fmod(angle + 2.0 * kPi * speed * kTs, 2.0 * kPi);
    const double e = 0.1 * std::sin(3.0 * angle) + 0.05 * std::cos(5.0 * angle + 0.4);
    if (a.step(angle, speed, e) != b.step(angle, speed, e)) ++differing;
  }
  EXPECT_EQ(differing, 0);
  EXPECT_NE(a.output_A(), 0.0);
}

TEST(RcLowBoost, RejectsAShelfItCannotRealise) {
  RepetitiveControllerParams p = shipped_like();
  for (double b : {0.0, -2.0, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()}) {
    p.low_boost = b;
    EXPECT_FALSE(repetitive_controller_problem(p).empty()) << b;
  }
  p.low_boost = 2.0;
  p.low_boost_corner_rad_s = 0.0;
  EXPECT_FALSE(repetitive_controller_problem(p).empty());
  p.low_boost_corner_rad_s = 0.6 * kPi / kTs;  // the zero b w_b beyond Nyquist
  EXPECT_FALSE(repetitive_controller_problem(p).empty());
  EXPECT_THROW(RepetitiveController{p}, std::invalid_argument);
  p.low_boost_corner_rad_s = 1000.0;
  EXPECT_TRUE(repetitive_controller_problem(p).empty());
  p.low_boost = 0.5;  // a cut is a shelf too
  EXPECT_TRUE(repetitive_controller_problem(p).empty());
}

}  // namespace
}  // namespace ambd::control
