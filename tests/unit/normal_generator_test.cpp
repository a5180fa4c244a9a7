// NormalGenerator (ziggurat) against the standard normal distribution's closed forms.
#include "control/plant/normal_generator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace ambd::plant {
namespace {

constexpr std::size_t kN = 1'000'000;

std::vector<double> draws(std::uint64_t seed, std::size_t n = kN) {
  NormalGenerator g(seed);
  std::vector<double> x(n);
  for (double& v : x) v = g();
  return x;
}

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::numbers::sqrt2);
}

TEST(NormalGenerator, TableLayersHaveEqualAreas) {
  const ZigguratTable& t = ziggurat_table();
  // Layer i >= 1 is the rectangle x[i] (f[i + 1] - f[i]); the base layer is x[0] f(r).
  const double v = t.x[0] * t.f[1];
  for (std::size_t i = 1; i < ZigguratTable::kLayers; ++i) {
    EXPECT_NEAR(t.x[i] * (t.f[i + 1] - t.f[i]), v, 1e-15) << i;
  }
  EXPECT_EQ(t.x[1], ZigguratTable::kR);
  EXPECT_EQ(t.f[ZigguratTable::kLayers], 1.0);
  // The base layer holds the rectangle under f(r) and the tail: sqrt(pi / 2) erfc(r / sqrt 2).
  const double tail = std::sqrt(0.5 * std::numbers::pi) * std::erfc(t.x[1] / std::numbers::sqrt2);
  EXPECT_NEAR(v, t.x[1] * t.f[1] + tail, 1e-16);
}

TEST(NormalGenerator, MomentsAreThoseOfTheStandardNormal) {
  const std::vector<double> x = draws(42);
  double m1 = 0.0, m2 = 0.0, m3 = 0.0, m4 = 0.0, lag1 = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double v = x[k];
    m1 += v;
    m2 += v * v;
    m3 += v * v * v;
    m4 += v * v * v * v;
    if (k > 0) lag1 += v * x[k - 1];
  }
  const double n = static_cast<double>(x.size());
  m1 /= n;
  m2 /= n;
  m3 /= n;
  m4 /= n;
  lag1 /= n - 1.0;
  // Five standard errors: sqrt(1/n), sqrt(2/n), sqrt(15/n), sqrt(96/n), sqrt(1/n).
  EXPECT_NEAR(m1, 0.0, 5.0 * std::sqrt(1.0 / n));
  EXPECT_NEAR(m2, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m3, 0.0, 5.0 * std::sqrt(15.0 / n));
  EXPECT_NEAR(m4, 3.0, 5.0 * std::sqrt(96.0 / n));
  EXPECT_NEAR(lag1, 0.0, 5.0 * std::sqrt(1.0 / n));
}

TEST(NormalGenerator, KolmogorovSmirnovDistanceToTheNormalCdfIsSmall) {
  std::vector<double> x = draws(7);
  std::sort(x.begin(), x.end());
  double d = 0.0;
  const double n = static_cast<double>(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double f = normal_cdf(x[k]);
    d = std::max({d, f - static_cast<double>(k) / n, static_cast<double>(k + 1) / n - f});
  }
  // sqrt(n) D exceeds 1.95 with probability 0.001 for a correct generator.
  EXPECT_LT(std::sqrt(n) * d, 1.95);
}

TEST(NormalGenerator, TailsBeyondTheBaseLayerHaveTheirMass) {
  // Beyond r = 3.654 the deviates come from the separate tail method.
  const std::vector<double> x = draws(3);
  for (const double edge : {ZigguratTable::kR, 4.0}) {
    const double p = std::erfc(edge / std::numbers::sqrt2);  // P(|x| > edge)
    const double expected = p * static_cast<double>(x.size());
    const auto count =
        std::count_if(x.begin(), x.end(), [edge](double v) { return std::abs(v) > edge; });
    EXPECT_NEAR(static_cast<double>(count), expected, 5.0 * std::sqrt(expected)) << edge;
  }
  const auto positive =
      std::count_if(x.begin(), x.end(), [](double v) { return v > ZigguratTable::kR; });
  const auto negative =
      std::count_if(x.begin(), x.end(), [](double v) { return v < -ZigguratTable::kR; });
  EXPECT_GT(positive, 0);
  EXPECT_GT(negative, 0);
}

TEST(NormalGenerator, SequenceIsAFunctionOfTheSeed) {
  EXPECT_EQ(draws(11, 1000), draws(11, 1000));
  const std::vector<double> a = draws(11, 1000);
  const std::vector<double> b = draws(12, 1000);
  int same = 0;
  for (std::size_t k = 0; k < a.size(); ++k) same += a[k] == b[k] ? 1 : 0;
  EXPECT_EQ(same, 0);
}

}  // namespace
}  // namespace ambd::plant
