#include "control/dsp/transfer_function.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "control/dsp/polynomial.hpp"
#include "discrete_simulation.hpp"

namespace ambd::control {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

double relative_error(Complex got, Complex want) {
  return std::abs(got - want) / std::abs(want);
}

// A third-order AMB-like loop element: a lightly damped 200 Hz mode, a real pole and a zero.
ContinuousTf third_order() {
  const double w0 = 2.0 * kPi * 200.0;
  const double zeta = 0.1;
  const std::vector<double> num = poly::multiply({1.0 / 300.0, 1.0}, {w0 * w0});
  const std::vector<double> den =
      poly::multiply({1.0, 2.0 * zeta * w0, w0 * w0}, {1.0 / 2000.0, 1.0});
  return ContinuousTf(num, den);
}

std::vector<double> unit_step(std::size_t n) {
  return std::vector<double>(n, 1.0);
}

TEST(ContinuousTf, EvaluatesAndStripsLeadingZeros) {
  const ContinuousTf h({0.0, 1.0, 2.0}, {1.0, 3.0, 2.0});  // (s + 2)/((s + 1)(s + 2))
  EXPECT_EQ(h.num().size(), 2u);
  EXPECT_EQ(h.order(), 2u);
  EXPECT_TRUE(h.proper());
  const Complex s(1.0, 1.0);
  EXPECT_LT(relative_error(h.evaluate(s), 1.0 / (s + 1.0)), 1e-15);
  EXPECT_LT(relative_error(h.frequency_response(3.0), 1.0 / Complex(1.0, 3.0)), 1e-15);
}

TEST(ContinuousTf, RejectsBadInput) {
  EXPECT_THROW(ContinuousTf({1.0}, {0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(ContinuousTf({1.0}, {}), std::invalid_argument);
  EXPECT_THROW(ContinuousTf({std::nan("")}, {1.0}), std::invalid_argument);
  const ContinuousTf pd({0.01, 1.0}, {1.0});  // improper: fine to evaluate, not to discretise
  EXPECT_FALSE(pd.proper());
  EXPECT_THROW((void)tustin(pd, 1e-4), std::invalid_argument);
  EXPECT_THROW((void)zoh(pd, 1e-4), std::invalid_argument);
}

TEST(DiscreteTf, NormalisesAndEvaluates) {
  const DiscreteTf h({2.0, 1.0}, {4.0, -2.0}, 0.1);  // (2 + q)/(4 - 2q) = (0.5 + 0.25q)/(1 - 0.5q)
  EXPECT_DOUBLE_EQ(h.a()[0], 1.0);
  EXPECT_DOUBLE_EQ(h.a()[1], -0.5);
  EXPECT_DOUBLE_EQ(h.b()[0], 0.5);
  EXPECT_DOUBLE_EQ(h.b()[1], 0.25);
  const Complex z(0.3, 0.8);
  EXPECT_LT(relative_error(h.evaluate(z), (2.0 + 1.0 / z) / (4.0 - 2.0 / z)), 1e-15);
  const double w = 7.0;
  EXPECT_LT(relative_error(h.frequency_response(w), h.evaluate(std::polar(1.0, w * 0.1))), 1e-15);
  EXPECT_THROW(DiscreteTf({1.0}, {0.0, 1.0}, 0.1), std::invalid_argument);
  EXPECT_THROW(DiscreteTf({1.0}, {1.0}, 0.0), std::invalid_argument);
}

TEST(Tustin, FirstOrderMatchesClosedForm) {
  // Paper A's G2 = (0.002 s + 1)/(0.0001 s + 1) at 10 kHz: c = 2e4, so
  // H(z) = (41 - 39 z^-1)/(3 - z^-1).
  const DiscreteTf h = tustin(ContinuousTf({0.002, 1.0}, {1e-4, 1.0}), 1e-4);
  ASSERT_EQ(h.b().size(), 2u);
  EXPECT_NEAR(h.b()[0], 41.0 / 3.0, 1e-12);
  EXPECT_NEAR(h.b()[1], -13.0, 1e-12);
  EXPECT_NEAR(h.a()[1], -1.0 / 3.0, 1e-15);
}

TEST(Tustin, IsTheBilinearMapAtEveryFrequencyForAnyOrder) {
  // H_d(e^{j w Ts}) = H(j c tan(w Ts / 2)) exactly, with c = 2/Ts or the prewarped constant.
  const ContinuousTf h = third_order();
  const double ts = 1e-4;
  const double prewarp = 2.0 * kPi * 200.0;
  const DiscreteTf plain = tustin(h, ts);
  const DiscreteTf warped = tustin(h, ts, prewarp);
  EXPECT_EQ(plain.a().size(), 4u);
  const double c_warped = prewarp / std::tan(prewarp * ts / 2.0);
  for (double f_hz : {1.0, 50.0, 199.0, 700.0, 2000.0, 4900.0}) {
    const double w = 2.0 * kPi * f_hz;
    const double t = std::tan(w * ts / 2.0);
    EXPECT_LT(relative_error(plain.frequency_response(w), h.evaluate({0.0, 2.0 / ts * t})), 1e-10)
        << f_hz;
    EXPECT_LT(relative_error(warped.frequency_response(w), h.evaluate({0.0, c_warped * t})), 1e-10)
        << f_hz;
  }
}

TEST(Tustin, PrewarpMatchesExactlyAtThePrewarpFrequencyAndAtDc) {
  const ContinuousTf h = third_order();
  const double ts = 1e-4;
  for (double prewarp : {2.0 * kPi * 200.0, 2.0 * kPi * 1500.0, 2.0 * kPi * 4000.0}) {
    const DiscreteTf d = tustin(h, ts, prewarp);
    EXPECT_LT(relative_error(d.frequency_response(prewarp), h.frequency_response(prewarp)), 1e-10);
    EXPECT_LT(relative_error(d.evaluate(1.0), h.evaluate(0.0)), 1e-12);
  }
  // Without prewarping the 200 Hz resonance moves (here by ~0.5 %), which a lightly damped
  // mode shows as a large error at its peak: the test above is not trivially satisfied.
  const double w0 = 2.0 * kPi * 200.0;
  EXPECT_GT(relative_error(tustin(h, ts).frequency_response(w0), h.frequency_response(w0)), 0.01);
  // And w -> 0 agrees for the plain map too.
  EXPECT_LT(relative_error(tustin(h, ts).frequency_response(1e-3), h.frequency_response(1e-3)),
            1e-10);
  EXPECT_THROW((void)tustin(h, ts, kPi / ts), std::invalid_argument);
  EXPECT_THROW((void)tustin(h, ts, -1.0), std::invalid_argument);
}

TEST(Zoh, StepResponseOfThirdOrderRealPolesIsExactAtSamples) {
  // 6/((s+1)(s+2)(s+3)): step response 1 - 3 e^-t + 3 e^-2t - e^-3t.
  const ContinuousTf h({6.0}, poly::multiply(poly::multiply({1.0, 1.0}, {1.0, 2.0}), {1.0, 3.0}));
  const double ts = 0.05;
  const DiscreteTf d = zoh(h, ts);
  EXPECT_EQ(d.b()[0], 0.0);  // strictly proper: no feedthrough
  const std::vector<double> y = test::difference_equation(d, unit_step(200));
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * ts;
    const double want = 1.0 - 3.0 * std::exp(-t) + 3.0 * std::exp(-2.0 * t) - std::exp(-3.0 * t);
    ASSERT_NEAR(y[k], want, 1e-12) << "k = " << k;
  }
}

TEST(Zoh, StepResponseOfLightlyDampedModeWithZeroIsExactAtSamples) {
  // w^2 (s/wz + 1)/(s^2 + 2 zeta w s + w^2): step = y2 + y2'/wz with y2 the standard step.
  const double w = 2.0 * kPi * 200.0;
  const double zeta = 0.1;
  const double wz = 1000.0;
  const double ts = 1e-4;
  const ContinuousTf h({w * w / wz, w * w}, {1.0, 2.0 * zeta * w, w * w});
  const DiscreteTf d = zoh(h, ts);
  const std::vector<double> y = test::difference_equation(d, unit_step(500));
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * ts;
    const double decay = std::exp(-zeta * w * t);
    const double y2 =
        1.0 - decay * (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
    const double dy2 = w / std::sqrt(1.0 - zeta * zeta) * decay * std::sin(wd * t);
    ASSERT_NEAR(y[k], y2 + dy2 / wz, 1e-11) << "k = " << k;
  }
}

TEST(Zoh, BiproperLeadStepStartsAtItsHighFrequencyGain) {
  // (s/wz + 1)/(s/wp + 1): step = 1 + (wp/wz - 1) e^{-wp t}, right-continuous at t = 0.
  const double wz = 500.0;
  const double wp = 1e4;
  const double ts = 1e-4;
  const DiscreteTf d = zoh(ContinuousTf({1.0 / wz, 1.0}, {1.0 / wp, 1.0}), ts);
  const std::vector<double> y = test::difference_equation(d, unit_step(100));
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * ts;
    ASSERT_NEAR(y[k], 1.0 + (wp / wz - 1.0) * std::exp(-wp * t), 1e-12) << "k = " << k;
  }
}

TEST(Zoh, DoubleIntegratorHasTheTextbookCoefficients) {
  // 1/s^2 -> Ts^2/2 (z^-1 + z^-2)/(1 - z^-1)^2.
  const double ts = 1e-3;
  const DiscreteTf d = zoh(ContinuousTf({1.0}, {1.0, 0.0, 0.0}), ts);
  ASSERT_EQ(d.b().size(), 3u);
  ASSERT_EQ(d.a().size(), 3u);
  EXPECT_NEAR(d.b()[0], 0.0, 1e-20);
  EXPECT_NEAR(d.b()[1], ts * ts / 2.0, 1e-18);
  EXPECT_NEAR(d.b()[2], ts * ts / 2.0, 1e-18);
  EXPECT_NEAR(d.a()[1], -2.0, 1e-14);
  EXPECT_NEAR(d.a()[2], 1.0, 1e-14);
}

TEST(Zoh, PolesMapToExpOfPoleTimesTs) {
  const double ts = 0.01;
  const DiscreteTf d = zoh(ContinuousTf({1.0, 5.0}, poly::multiply({1.0, 1.0}, {1.0, 20.0})), ts);
  const std::vector<double> want =
      poly::multiply({1.0, -std::exp(-ts)}, {1.0, -std::exp(-20 * ts)});
  ASSERT_EQ(d.a().size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(d.a()[i], want[i], 1e-14);
  // A constant stays a constant.
  const DiscreteTf gain = zoh(ContinuousTf({3.0}, {2.0}), ts);
  EXPECT_EQ(gain.b(), std::vector<double>{1.5});
  EXPECT_EQ(gain.a(), std::vector<double>{1.0});
}

}  // namespace
}  // namespace ambd::control
