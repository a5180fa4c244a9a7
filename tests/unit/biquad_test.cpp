#include "control/dsp/biquad.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Biquad, ResonatorImpulseResponseIsAnalytic) {
  // 1/(1 - 2 r cos(th) z^-1 + r^2 z^-2): h_k = r^k sin((k + 1) th) / sin(th).
  const double r = 0.97;
  const double th = 2.0 * kPi * 0.07;
  Biquad f({1.0, 0.0, 0.0, -2.0 * r * std::cos(th), r * r});
  for (int k = 0; k < 300; ++k) {
    const double y = f.step(k == 0 ? 1.0 : 0.0);
    const double want = std::pow(r, k) * std::sin((k + 1) * th) / std::sin(th);
    ASSERT_NEAR(y, want, 1e-13) << "k = " << k;
  }
  EXPECT_TRUE(f.coefficients().stable());
  EXPECT_FALSE(BiquadCoefficients({1.0, 0.0, 0.0, -2.0, 1.0}).stable());  // double pole at 1
}

TEST(Biquad, FirPartAndReset) {
  Biquad f({1.0, 2.0, 3.0, 0.0, 0.0});
  const std::vector<double> want{1.0, 2.0, 3.0, 0.0, 0.0};
  for (double w : want) EXPECT_DOUBLE_EQ(f.step(w == 1.0 && f.output() == 0.0 ? 1.0 : 0.0), w);
  f.step(5.0);
  f.reset();
  EXPECT_EQ(f.output(), 0.0);
  EXPECT_DOUBLE_EQ(f.step(1.0), 1.0);
  EXPECT_DOUBLE_EQ(f.step(0.0), 2.0);  // the state after reset was zero
}

TEST(Biquad, DcGainAfterSettleAndEvaluateAgree) {
  const BiquadCoefficients c{0.2, -0.1, 0.05, -1.2, 0.5};
  Biquad f(c);
  const double dc = (c.b0 + c.b1 + c.b2) / (1.0 + c.a1 + c.a2);
  EXPECT_NEAR(f.evaluate(1.0).real(), dc, 1e-15);
  f.settle(2.0);
  for (int k = 0; k < 20; ++k) EXPECT_NEAR(f.step(2.0), 2.0 * dc, 1e-14);
}

TEST(Biquad, NonFiniteInputIsRejectedAndTheStateKept) {
  Biquad clean({0.3, 0.1, -0.2, -0.9, 0.3});
  Biquad guarded = clean;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise;
  for (int k = 0; k < 200; ++k) {
    const double x = noise(rng);
    if (k == 50 || k == 120) {
      const double before = guarded.output();
      const double bad = k == 50 ? std::numeric_limits<double>::quiet_NaN()
                                 : std::numeric_limits<double>::infinity();
      EXPECT_EQ(guarded.step(bad), before);  // holds the last output
    }
    ASSERT_EQ(guarded.step(x), clean.step(x)) << "k = " << k;
  }
  EXPECT_EQ(guarded.rejected(), 2u);
  EXPECT_EQ(clean.rejected(), 0u);
}

TEST(Biquad, UnstableSectionNeverEmitsNonFinite) {
  Biquad f({1.0, 0.0, 0.0, -3.0, 0.0});  // pole at z = 3
  for (int k = 0; k < 2000; ++k) ASSERT_TRUE(std::isfinite(f.step(1.0)));
  EXPECT_GT(f.rejected(), 0u);
}

TEST(Biquad, SetCoefficientsKeepsStateAndRefusesNonFinite) {
  Biquad f({1.0, 0.0, 0.0, -0.5, 0.0});
  f.step(1.0);  // y = 1, s1 = 0.5
  EXPECT_TRUE(f.set_coefficients({2.0, 0.0, 0.0, -0.5, 0.0}));
  EXPECT_DOUBLE_EQ(f.step(0.0), 0.5);  // the old state carried over
  EXPECT_FALSE(f.set_coefficients({std::nan(""), 0.0, 0.0, 0.0, 0.0}));
  EXPECT_DOUBLE_EQ(f.coefficients().b0, 2.0);
  EXPECT_THROW(Biquad({1.0, std::nan(""), 0.0, 0.0, 0.0}), std::invalid_argument);
}

TEST(SosFilter, CascadeIsTheProductOfItsSections) {
  const std::vector<BiquadCoefficients> sections{{0.5, 0.2, 0.0, -0.3, 0.0},
                                                 {1.0, -1.0, 0.5, -1.5, 0.8}};
  SosFilter<3> cascade(sections);
  Biquad first(sections[0]);
  Biquad second(sections[1]);
  EXPECT_EQ(cascade.size(), 2u);
  EXPECT_EQ(SosFilter<3>::capacity(), 3u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 500; ++k) {
    const double x = u(rng);
    ASSERT_EQ(cascade.step(x), second.step(first.step(x)));
  }
  const std::complex<double> z = std::polar(0.9, 0.4);
  EXPECT_LT(std::abs(cascade.evaluate(z) - sections[0].evaluate(z) * sections[1].evaluate(z)),
            1e-15);
  EXPECT_EQ(cascade.step(std::nan("")), cascade.output());
  EXPECT_EQ(cascade.rejected(), 1u);
}

TEST(SosFilter, EmptyIsIdentityAndCapacityIsEnforced) {
  SosFilter<2> identity;
  EXPECT_EQ(identity.step(3.25), 3.25);
  const std::vector<BiquadCoefficients> three(3);
  EXPECT_THROW(SosFilter<2>{three}, std::length_error);
}

}  // namespace
}  // namespace ambd::control
