// The stream's decimation filter: flat in the band it keeps, and what would fold into it from
// above the new Nyquist frequency is suppressed; the time channel comes out exact.
#include "web/telemetry_decimator.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace {

using ambd::web::TelemetryDecimator;

// The peak output amplitude of a unit tone at f_hz (10 kHz in, 5 kHz out), after the start.
double gain(double f_hz) {
  TelemetryDecimator d(2);
  TelemetryDecimator::Sample in{};
  TelemetryDecimator::Sample out{};
  double peak = 0.0;
  for (int n = 0; n < 20000; ++n) {
    in[0] = std::cos(2.0 * std::numbers::pi * f_hz * n / 10000.0);
    if (d.push(in, out) && n > 1000) peak = std::max(peak, std::abs(out[0]));
  }
  return peak;
}

TEST(TelemetryDecimator, FlatToTwoKilohertzAndNoAliasFromAbove) {
  EXPECT_EQ(TelemetryDecimator::factor_for(10000.0, 5000.0), 2u);
  EXPECT_EQ(TelemetryDecimator::factor_for(4000.0, 5000.0), 1u);
  EXPECT_EQ(TelemetryDecimator::factor_for(20000.0, 5000.0), 4u);
  for (const double f : {0.0, 60.0, 500.0, 1000.0, 1500.0, 2000.0}) {
    EXPECT_NEAR(20.0 * std::log10(gain(f)), 0.0, 0.1) << f;
  }
  // Tones that would fold to 2.5 kHz and below: at least 70 dB down.
  for (const double f : {2500.0, 3000.0, 4000.0, 4900.0}) {
    EXPECT_LT(20.0 * std::log10(gain(f)), -70.0) << f;
  }
}

TEST(TelemetryDecimator, TimeComesOutAsTheCentreSample) {
  TelemetryDecimator d(2);
  TelemetryDecimator::Sample in{};
  TelemetryDecimator::Sample out{};
  int outputs = 0;
  for (int n = 0; n < 1000; ++n) {
    in[16] = 100.0 + n * 1e-4;
    if (d.push(in, out)) {
      EXPECT_NEAR(out[16], 100.0 + (n - static_cast<int>(d.delay_samples())) * 1e-4, 1e-9);
      ++outputs;
    }
  }
  EXPECT_EQ(outputs, (999 - 127) / 2 + 1);  // from the 128th input (history full), every 2nd
  d.reset();
  EXPECT_FALSE(d.push(in, out));
}

TEST(TelemetryDecimator, FactorOnePassesEverySample) {
  TelemetryDecimator d(1);
  TelemetryDecimator::Sample in{};
  TelemetryDecimator::Sample out{};
  in[3] = 7.5;
  ASSERT_TRUE(d.push(in, out));
  EXPECT_EQ(out[3], 7.5);
  EXPECT_THROW(TelemetryDecimator(2, 4), std::invalid_argument);
  EXPECT_THROW(TelemetryDecimator(0), std::invalid_argument);
}

}  // namespace
