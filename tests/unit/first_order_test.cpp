#include "control/dsp/first_order.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "control/dsp/transfer_function.hpp"

namespace ambd::control {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kTs = 1e-4;

Complex continuous_low_pass(double wc, double w) {
  return wc / Complex(wc, w);
}
Complex continuous_lead_lag(double wz, double wp, double w) {
  return Complex(1.0, w / wz) / Complex(1.0, w / wp);
}

TEST(FirstOrderLowPass, ZohStepResponseIsExactAtSamples) {
  const double wc = 1e4;  // paper A's Q(s) corner
  FirstOrderLowPass q(wc, kTs, FirstOrderMethod::kZoh);
  for (int k = 0; k < 100; ++k) {
    const double y = q.step(1.0);
    // The output at sample k is the continuous response at t = k Ts to a step held from 0.
    ASSERT_NEAR(y, 1.0 - std::exp(-wc * k * kTs), 1e-15) << "k = " << k;
  }
}

TEST(FirstOrderLowPass, PrewarpedTustinIsExactAtTheCornerAndDc) {
  for (double wc : {2.0 * kPi * 50.0, 1e4, 2.0 * kPi * 4000.0}) {
    const FirstOrderLowPass q(wc, kTs, FirstOrderMethod::kTustinPrewarped);
    const Complex at_corner = q.frequency_response(wc);
    EXPECT_NEAR(std::abs(at_corner), 1.0 / std::sqrt(2.0), 1e-14) << wc;
    EXPECT_NEAR(std::arg(at_corner), -kPi / 4.0, 1e-14) << wc;
    EXPECT_NEAR(std::abs(q.frequency_response(0.0) - 1.0), 0.0, 1e-15);
  }
}

TEST(FirstOrderLowPass, PlainTustinMatchesAsOmegaGoesToZeroAndWarpsTheCorner) {
  const double wc = 1e4;
  const FirstOrderLowPass q(wc, kTs, FirstOrderMethod::kTustin);
  for (double w : {1e-2, 1.0, 10.0}) {
    EXPECT_LT(std::abs(q.frequency_response(w) - continuous_low_pass(wc, w)), 1e-8) << w;
  }
  EXPECT_LT(std::abs(q.frequency_response(kPi / kTs)), 1e-12);  // zero at Nyquist
  // At 1e4 rad/s (a sixth of the sampling rate) the warp is visible: the gain is not 1/sqrt(2).
  EXPECT_GT(std::abs(std::abs(q.frequency_response(wc)) - 1.0 / std::sqrt(2.0)), 0.01);
}

TEST(FirstOrderLowPass, CoefficientsAgreeWithTheGeneralTustin) {
  const double wc = 3000.0;
  const DiscreteTf general = tustin(ContinuousTf({wc}, {1.0, wc}), kTs, wc);
  const FirstOrderLowPass q(wc, kTs, FirstOrderMethod::kTustinPrewarped);
  EXPECT_NEAR(q.coefficients().b0, general.b()[0], 1e-15);
  EXPECT_NEAR(q.coefficients().b1, general.b()[1], 1e-15);
  EXPECT_NEAR(q.coefficients().a1, general.a()[1], 1e-15);
  const DiscreteTf held = zoh(ContinuousTf({wc}, {1.0, wc}), kTs);
  const FirstOrderLowPass z(wc, kTs, FirstOrderMethod::kZoh);
  EXPECT_NEAR(z.coefficients().b1, held.b()[1], 1e-15);
  EXPECT_NEAR(z.coefficients().a1, held.a()[1], 1e-15);
}

TEST(FirstOrderLowPass, SimulatedSineMatchesFrequencyResponse) {
  // 250 Hz at 10 kHz: exactly 40 samples per period, so a whole-period projection is exact.
  const double w = 2.0 * kPi * 250.0;
  FirstOrderLowPass q(2.0 * kPi * 300.0, kTs, FirstOrderMethod::kTustinPrewarped);
  const int period = 40;
  double re = 0.0;
  double im = 0.0;
  for (int k = 0; k < 60 * period; ++k) {
    const double y = q.step(std::sin(w * k * kTs));
    if (k >= 50 * period) {  // transient (time constant ~5 samples) long gone
      re += 2.0 * y * std::sin(w * k * kTs) / (10 * period);
      im += 2.0 * y * std::cos(w * k * kTs) / (10 * period);
    }
  }
  const Complex h = q.frequency_response(w);
  EXPECT_NEAR(re, h.real(), 1e-12);
  EXPECT_NEAR(im, h.imag(), 1e-12);
}

TEST(FirstOrderLowPass, SettleAndRejectNonFinite) {
  FirstOrderLowPass q(500.0, kTs, FirstOrderMethod::kTustin);
  q.settle(-3.0);
  EXPECT_NEAR(q.step(-3.0), -3.0, 1e-14);
  EXPECT_EQ(q.step(std::nan("")), q.output());
  EXPECT_EQ(q.rejected(), 1u);
  EXPECT_NEAR(q.step(-3.0), -3.0, 1e-14);  // the NaN left no trace
  EXPECT_THROW(FirstOrderLowPass(0.0, kTs, FirstOrderMethod::kTustin), std::invalid_argument);
  EXPECT_THROW(FirstOrderLowPass(4e4, kTs, FirstOrderMethod::kTustinPrewarped),
               std::invalid_argument);  // above Nyquist (31416 rad/s)
  EXPECT_NO_THROW(FirstOrderLowPass(4e4, kTs, FirstOrderMethod::kZoh));
}

TEST(LeadLag, ExactAtCentreFrequencyAndDc) {
  // Paper A's G2 = (0.002 s + 1)/(0.0001 s + 1): wz = 500, wp = 1e4, centre 2236 rad/s.
  const double wz = 500.0;
  const double wp = 1e4;
  const LeadLag g2(wz, wp, kTs);
  const double wm = g2.centre_rad_s();
  EXPECT_NEAR(wm, std::sqrt(5e6), 1e-9);
  const Complex h = g2.frequency_response(wm);
  EXPECT_LT(std::abs(h - continuous_lead_lag(wz, wp, wm)), 1e-13);
  EXPECT_NEAR(std::abs(h), std::sqrt(wp / wz), 1e-13);
  EXPECT_NEAR(std::arg(h), std::asin((wp - wz) / (wp + wz)), 1e-13);
  EXPECT_NEAR(std::abs(g2.frequency_response(0.0) - 1.0), 0.0, 1e-14);
  // Elsewhere it is an approximation (so the centre test is not vacuous).
  EXPECT_GT(std::abs(g2.frequency_response(1e4) - continuous_lead_lag(wz, wp, 1e4)), 1e-3);
}

TEST(LeadLag, StepStartsAtDiscreteHighFrequencyGainAndSettlesToOne) {
  LeadLag lag(3000.0, 300.0, kTs);  // a lag: wz > wp
  const double first = lag.step(1.0);
  EXPECT_NEAR(first, lag.coefficients().b0, 1e-15);
  EXPECT_LT(first, 1.0);
  double y = first;
  for (int k = 0; k < 2000; ++k) y = lag.step(1.0);
  EXPECT_NEAR(y, 1.0, 1e-12);
  EXPECT_THROW(LeadLag(-1.0, 300.0, kTs), std::invalid_argument);
  EXPECT_THROW(LeadLag(1e5, 1e5, kTs), std::invalid_argument);  // centre above Nyquist
}

}  // namespace
}  // namespace ambd::control
