#include "control/dsp/signal_stats.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

TEST(SignalStats, PeakAndRmsOfAnOffsetSineOverWholePeriods) {
  // 1 V offset + 2 V-peak sine, 10 whole periods: rms = sqrt(1 + 2^2 / 2), mean kept.
  std::vector<double> x(1000);
  for (std::size_t k = 0; k < x.size(); ++k) {
    x[k] =
        1.0 + 2.0 * std::sin(2.0 * std::numbers::pi * 10.0 * static_cast<double>(k) / 1000.0 + 0.3);
  }
  EXPECT_NEAR(rms(x), std::sqrt(3.0), 1e-12);
  // 100 samples per period: the sampled crest is within 2 (1 - cos(pi / 100)) of the true one.
  EXPECT_LE(peak_abs(x), 3.0);
  EXPECT_GE(peak_abs(x), 3.0 - 2.0 * (1.0 - std::cos(std::numbers::pi / 100.0)));
}

TEST(SignalStats, PeakIsOfTheAbsoluteValue) {
  const std::vector<double> x = {0.5, -2.5, 1.0};
  EXPECT_EQ(peak_abs(x), 2.5);
  EXPECT_NEAR(rms(x), std::sqrt((0.25 + 6.25 + 1.0) / 3.0), 1e-15);
}

TEST(SignalStats, EmptyOrNaNRecordsGiveNaN) {
  EXPECT_TRUE(std::isnan(peak_abs({})));
  EXPECT_TRUE(std::isnan(rms({})));
  const std::vector<double> x = {1.0, std::nan(""), 100.0};
  EXPECT_TRUE(std::isnan(peak_abs(x)));
  EXPECT_TRUE(std::isnan(rms(x)));
}

TEST(SignalStats, MeanAndRangeAreSigned) {
  const std::vector<double> x = {0.5, -2.5, 1.0, 4.0};
  EXPECT_DOUBLE_EQ(mean(x), 0.75);
  EXPECT_EQ(range(x).min, -2.5);
  EXPECT_EQ(range(x).max, 4.0);
  EXPECT_TRUE(std::isnan(mean({})));
  EXPECT_TRUE(std::isnan(range({}).min));
  const std::vector<double> bad = {1.0, std::nan(""), -3.0};
  EXPECT_TRUE(std::isnan(range(bad).max));
  EXPECT_TRUE(std::isnan(range(bad).min));
}

}  // namespace
}  // namespace ambd::control
