#include "control/dsp/second_order_sections.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "control/dsp/polynomial.hpp"
#include "control/dsp/transfer_function.hpp"
#include "discrete_simulation.hpp"

namespace ambd::control {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

// Fifth order: two lightly damped modes (180 Hz, 1.1 kHz), a real pole, two real zeros.
ContinuousTf fifth_order() {
  const auto mode = [](double f_hz, double zeta) {
    const double w = 2.0 * kPi * f_hz;
    return std::vector<double>{1.0 / (w * w), 2.0 * zeta / w, 1.0};
  };
  const std::vector<double> den =
      poly::multiply(poly::multiply(mode(180.0, 0.05), mode(1100.0, 0.02)), {1.0 / 3000.0, 1.0});
  const std::vector<double> num = poly::multiply({1.0 / 400.0, 1.0}, {1.0 / 5000.0, -1.0});
  return ContinuousTf(num, den);
}

// Relative |H_sos - H_tf| on the unit circle (up to max_hz) and at points off it.
double max_relative_mismatch(const SosFilter<8>& sos, const DiscreteTf& tf,
                             double max_hz = 4999.0) {
  double worst = 0.0;
  for (double f_hz : {0.0, 10.0, 89.0, 90.0, 179.0, 180.0, 600.0, 1100.0, 3000.0, 4000.0, 4999.0}) {
    if (f_hz > max_hz) continue;
    const Complex z = std::polar(1.0, 2.0 * kPi * f_hz * tf.ts_s());
    worst = std::max(worst, std::abs(sos.evaluate(z) - tf.evaluate(z)) / std::abs(tf.evaluate(z)));
  }
  for (Complex z : {Complex(0.5, 0.5), Complex(-1.3, 0.2), Complex(2.0, -1.0)}) {
    worst = std::max(worst, std::abs(sos.evaluate(z) - tf.evaluate(z)) / std::abs(tf.evaluate(z)));
  }
  return worst;
}

TEST(SecondOrderSections, ZohOfFifthOrderCascadeEqualsTransferFunction) {
  const DiscreteTf tf = zoh(fifth_order(), 1e-4);
  EXPECT_EQ(tf.b()[0], 0.0);  // strictly proper: the delay must survive the split
  const SosFilter<8> sos = make_sos_filter<8>(tf);
  EXPECT_EQ(sos.size(), 3u);
  EXPECT_LT(max_relative_mismatch(sos, tf), 1e-9);
  for (std::size_t i = 0; i < sos.size(); ++i) EXPECT_TRUE(sos.section(i).coefficients().stable());
}

TEST(SecondOrderSections, CascadeTimeResponseEqualsDifferenceEquation) {
  const DiscreteTf tf = tustin(fifth_order(), 1e-4, 2.0 * kPi * 180.0);
  SosFilter<8> sos = make_sos_filter<8>(tf);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise;
  std::vector<double> x(4000);
  for (double& v : x) v = noise(rng);
  const std::vector<double> want = test::difference_equation(tf, x);
  double peak = 0.0;
  double worst = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double y = sos.step(x[k]);
    peak = std::max(peak, std::abs(want[k]));
    worst = std::max(worst, std::abs(y - want[k]));
  }
  EXPECT_LT(worst, 1e-9 * peak);
}

TEST(SecondOrderSections, PaperAPhaseCompensatorWithIntegratorPole) {
  // G_f = (s + 1)/s ((0.002 s + 1)/(0.0001 s + 1))^2 at 10 kHz: a pole at exactly z = 1.
  const std::vector<double> lead = poly::multiply({0.002, 1.0}, {0.002, 1.0});
  const std::vector<double> lag = poly::multiply({1e-4, 1.0}, {1e-4, 1.0});
  const ContinuousTf gf(poly::multiply({1.0, 1.0}, lead), poly::multiply({1.0, 0.0}, lag));
  const DiscreteTf tf = tustin(gf, 1e-4);
  const std::vector<BiquadCoefficients> sections = to_second_order_sections(tf);
  ASSERT_EQ(sections.size(), 2u);
  const SosFilter<8> sos(sections);
  EXPECT_LT(max_relative_mismatch(sos, tf), 1e-10);
}

TEST(SecondOrderSections, EightLightlyDampedModesPairConjugatePoles) {
  std::vector<double> den{1.0};
  for (double f_hz : {90.0, 400.0, 1250.0, 3100.0}) {
    const double w = 2.0 * kPi * f_hz;
    den = poly::multiply(den, {1.0, 2.0 * 0.01 * w, w * w});
  }
  const DiscreteTf tf = tustin(ContinuousTf({den.back()}, den), 1e-4);
  const std::vector<BiquadCoefficients> sections = to_second_order_sections(tf);
  ASSERT_EQ(sections.size(), 4u);
  for (const BiquadCoefficients& s : sections) {
    EXPECT_TRUE(s.stable());
    EXPECT_LT(s.a1 * s.a1, 4.0 * s.a2);  // complex pair in one section
    EXPECT_EQ(s.b1, 2.0 * s.b0);         // Tustin's eightfold zero at z = -1 stays exact:
    EXPECT_EQ(s.b2, s.b0);               // (1 + z^-1)^2 in every section
  }
  // Near Nyquist |H| ~ 1e-23 is below what the direct form itself resolves: compare below it.
  EXPECT_LT(max_relative_mismatch(SosFilter<8>(sections), tf, 4000.0), 1e-8);
}

TEST(SecondOrderSections, DelaysConstantsAndCapacity) {
  const std::vector<BiquadCoefficients> delay =
      to_second_order_sections(DiscreteTf({0.0, 0.0, 2.0}, {1.0}, 1e-3));
  ASSERT_EQ(delay.size(), 1u);
  EXPECT_EQ(delay[0].b0, 0.0);
  EXPECT_EQ(delay[0].b1, 0.0);
  EXPECT_EQ(delay[0].b2, 2.0);

  const std::vector<BiquadCoefficients> gain =
      to_second_order_sections(DiscreteTf({3.0}, {2.0}, 1e-3));
  ASSERT_EQ(gain.size(), 1u);
  EXPECT_EQ(gain[0].b0, 1.5);
  EXPECT_EQ(gain[0].a1, 0.0);

  // Three real zeros, one real pole, one delay: FIR-heavy, the sections outnumber the poles.
  const DiscreteTf fir({0.0, 1.0, -0.6, -0.19, 0.084}, {1.0, -0.5}, 1e-3);
  const std::vector<BiquadCoefficients> s = to_second_order_sections(fir);
  EXPECT_EQ(s.size(), 2u);
  const Complex z = std::polar(1.0, 0.3);
  EXPECT_LT(std::abs(SosFilter<2>(s).evaluate(z) - fir.evaluate(z)), 1e-14);

  EXPECT_THROW((void)make_sos_filter<1>(zoh(fifth_order(), 1e-4)), std::length_error);
}

}  // namespace
}  // namespace ambd::control
