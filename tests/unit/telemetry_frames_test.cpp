// The stream's computed messages from known signals: the spectrum's line at its frequency and
// amplitude, the harmonics in dB at the right orders, the orbit and the trace's continuity.
#include "web/telemetry_frames.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

using namespace ambd::web;
using nlohmann::json;

// 1 s at 5 kHz: x = 2e-6 cos(2 pi 50 t) + 1e-7 cos(2 pi 150 t), y = the 50 Hz line in sine,
// current 0.5 A at 50 Hz, the rotor at 50 Hz.
StreamBuffer fill(std::size_t n = 5000) {
  StreamBuffer b(8192);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / 5000.0;
    const double w = 2.0 * std::numbers::pi * 50.0 * t;
    TelemetryDecimator::Sample s{};
    s[channel(StreamSignal::kDisplacement, 0)] = 2e-6 * std::cos(w) + 1e-7 * std::cos(3.0 * w);
    s[channel(StreamSignal::kDisplacement, 1)] = 2e-6 * std::sin(w);
    s[channel(StreamSignal::kCurrent, 0)] = 0.5 * std::cos(w);
    s[kTimeChannel] = 10.0 + t;
    s[kSpeedChannel] = 50.0;
    b.push(s);
  }
  return b;
}

StreamLayout layout() {
  return StreamLayout{{"x", "y"}, 5000.0, true, false};
}

TEST(TelemetryFrames, SpectrumHasTheLineAtItsFrequencyAndAmplitude) {
  const StreamBuffer b = fill();
  EXPECT_FALSE(spectrum_frame(b, layout(), StreamSignal::kDisplacement, 8000));  // too few
  const json m = json::parse(*spectrum_frame(b, layout(), StreamSignal::kDisplacement, 2000));
  EXPECT_EQ(m["type"], "spectrum");
  EXPECT_EQ(m["signal"], "displacement");
  EXPECT_EQ(m["unit"], "m");
  EXPECT_FALSE(m.contains("force_source"));
  EXPECT_DOUBLE_EQ(m["df_hz"].get<double>(), 2.5);
  ASSERT_EQ(m["axes"]["x"].size(), 1001u);
  EXPECT_NEAR(m["axes"]["x"][20].get<double>(), 2e-6, 2e-9);  // 50 Hz on bin 20
  EXPECT_NEAR(m["axes"]["x"][60].get<double>(), 1e-7, 1e-9);  // 150 Hz
  EXPECT_NEAR(m["axes"]["y"][20].get<double>(), 2e-6, 2e-9);
  EXPECT_LT(m["axes"]["x"][100].get<double>(), 1e-10);
  const json f = json::parse(*spectrum_frame(b, layout(), StreamSignal::kForceEstimate, 2000));
  EXPECT_EQ(f["force_source"], "estimate");
  EXPECT_EQ(f["unit"], "N");
}

TEST(TelemetryFrames, HarmonicsInDecibelsAtTheirOrders) {
  const StreamBuffer b = fill();
  const json m = json::parse(*harmonics_frame(b, layout()));
  EXPECT_EQ(m["type"], "harmonics");
  EXPECT_DOUBLE_EQ(m["speed_hz"].get<double>(), 50.0);
  EXPECT_EQ(m["force_source"], "estimate");
  const json& x = m["signals"]["displacement"]["x"];
  ASSERT_EQ(x.size(), 7u);
  EXPECT_NEAR(x[0].get<double>(), 20.0 * std::log10(2e-6), 0.01);
  EXPECT_NEAR(x[2].get<double>(), 20.0 * std::log10(1e-7), 0.05);
  EXPECT_LT(x[1].get<double>(), -200.0);  // nothing at 2x
  EXPECT_NEAR(m["signals"]["current"]["x"][0].get<double>(), 20.0 * std::log10(0.5), 0.01);
  EXPECT_TRUE(m["signals"].contains("force"));
  EXPECT_FALSE(m["signals"].contains("force_estimate"));
  // Standing rotor: no harmonics to read (null), but a message all the same.
  StreamBuffer still(64);
  TelemetryDecimator::Sample s{};
  for (int i = 0; i < 64; ++i) still.push(s);
  const json n = json::parse(*harmonics_frame(still, layout()));
  EXPECT_TRUE(n["signals"]["displacement"]["x"][0].is_null());
}

TEST(TelemetryFrames, OrbitAndContiguousTraces) {
  const StreamBuffer b = fill(1000);
  const json o = json::parse(*orbit_frame(b, layout(), 100));
  ASSERT_EQ(o["planes"].size(), 1u);
  EXPECT_EQ(o["planes"][0]["x_axis"], "x");
  ASSERT_EQ(o["planes"][0]["x_m"].size(), 100u);
  // A circle of radius 2 um (plus the small 3x line).
  const double r =
      std::hypot(o["planes"][0]["x_m"][7].get<double>(), o["planes"][0]["y_m"][7].get<double>());
  EXPECT_NEAR(r, 2e-6, 1.2e-7);

  std::uint64_t from = 0;
  const json t1 = json::parse(*trace_frame(b, layout(), from, 300));
  EXPECT_EQ(t1["samples"], 300);  // only the newest max_samples
  EXPECT_NEAR(t1["t0_s"].get<double>(), 10.0 + 700 / 5000.0, 1e-6);
  EXPECT_EQ(from, 1000u);
  EXPECT_FALSE(trace_frame(b, layout(), from, 300));  // nothing new
  EXPECT_EQ(t1["signals"]["displacement_m"]["x"].size(), 300u);
  EXPECT_EQ(t1["signals"]["force_N"]["y"].size(), 300u);
}

TEST(TelemetryFrames, NumbersHaveFourDigitsAndNonFiniteIsNull) {
  std::string s;
  append_number(s, 1.23456789e-6);
  s += ' ';
  append_number(s, std::nan(""));
  s += ' ';
  append_number(s, -INFINITY);
  EXPECT_EQ(s, "1.235e-06 null null");
}

}  // namespace
