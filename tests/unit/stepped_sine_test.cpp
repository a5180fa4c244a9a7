// The stepped sine (control/dsp/stepped_sine.hpp), the estimates made from its sums
// (control/design/measured_response.hpp) and the loop's excitation test
// (daemon/rt/excitation.hpp): exact over whole periods, settled on a known discrete system,
// a confidence that grows with noise, no allocation, and the stop in the period it is due.
#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control/design/measured_response.hpp"
#include "control/dsp/decibel.hpp"
#include "control/dsp/stepped_sine.hpp"
#include "daemon/rt/excitation.hpp"

namespace ambd {
namespace {

using C = std::complex<double>;
constexpr double kTs = 1e-4;

TEST(SteppedSine, BlocksAreWholePeriodsInWholeSamples) {
  control::SteppedSine s;
  for (double f : {10.0, 37.3, 123.4, 999.0, 2000.0, 4400.0}) {
    ASSERT_TRUE(s.start(f, kTs, {})) << f;
    const control::SineCorrelation& r = s.result();
    const double periods = r.frequency_hz * r.block_samples * kTs;
    EXPECT_NEAR(periods, std::round(periods), 1e-9) << f;
    EXPECT_NEAR(r.frequency_hz / f, 1.0, 0.05) << f;
  }
  EXPECT_FALSE(s.start(0.0, kTs, {}));
  EXPECT_FALSE(s.start(4600.0, kTs, {}));  // above 0.45 fs
  control::SteppedSineSettings one_block;
  one_block.blocks = 1;
  EXPECT_FALSE(s.start(100.0, kTs, one_block));
}

TEST(SteppedSine, PhasorOfAShiftedCosineIsExact) {
  control::SteppedSine s;
  ASSERT_TRUE(s.start(123.4, kTs, {}));
  const double f = s.result().frequency_hz;
  const C want = std::polar(0.7, 0.4);
  std::uint64_t k = 0;
  bool done = false;
  while (!done) {
    const double theta = 2.0 * std::numbers::pi * f * static_cast<double>(k) * kTs;
    // The generator's own excitation against an independent formula of the same phase.
    EXPECT_NEAR(s.unit(), std::sin(theta), 1e-9);
    const double x = std::real(want * std::polar(1.0, theta));
    done = s.record({s.unit(), x, 0.0});
    ++k;
  }
  EXPECT_EQ(k, s.total_samples());
  const control::SineCorrelation& r = s.result();
  for (std::uint32_t b = 0; b <= r.blocks; ++b) {
    EXPECT_NEAR(std::abs(r.phasor(control::SineChannel::kDisplacement, b) - want), 0.0, 1e-9);
    EXPECT_NEAR(std::abs(r.phasor(control::SineChannel::kExcitation, b) - C{0.0, -1.0}), 0.0, 1e-9);
  }
  EXPECT_DOUBLE_EQ(control::SteppedSine::duration_s(123.4, kTs, {}),
                   static_cast<double>(s.total_samples()) * kTs);
}

// y[k] = a y[k-1] + (1 - a) u[k]: H = (1 - a) / (1 - a z^-1). After settling, the measured
// ratio is H at the excited frequency.
C run_first_order(control::SteppedSine& s, double a, double noise_rms, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise_rms);
  double y = 0.0;
  bool done = false;
  while (!done) {
    const double u = s.unit();
    y = a * y + (1.0 - a) * u;
    done = s.record({u, y + (noise_rms > 0.0 ? n(rng) : 0.0), u});
  }
  const double w = 2.0 * std::numbers::pi * s.result().frequency_hz;
  return (1.0 - a) / (1.0 - a * std::polar(1.0, -w * kTs));
}

TEST(SteppedSine, SettlesThenMeasuresADiscreteSystem) {
  control::SteppedSine s;
  std::mt19937 rng(1);
  // 0.2 s of settling is 20 time constants: the start's transient is e^-20 of the response.
  control::SteppedSineSettings settled;
  settled.settle_min_s = 0.2;
  for (double f : {20.0, 200.0, 1500.0}) {
    ASSERT_TRUE(s.start(f, kTs, settled));
    const C h = run_first_order(s, 0.99, 0.0, rng);
    // The plant test's estimate: G = X / I, here y / u.
    const control::MeasuredResponse m = control::estimate_response(s.result(), false);
    EXPECT_NEAR(std::abs(m.plant / h - 1.0), 0.0, 1e-6) << f;
    EXPECT_NEAR(m.plant_coherence, 1.0, 1e-9);
    EXPECT_LT(m.plant_db_stderr, 1e-6);
  }
}

TEST(MeasuredResponse, NoiseLowersCoherenceAndWidensTheBound) {
  control::SteppedSine s;
  std::mt19937 rng(2);
  ASSERT_TRUE(s.start(300.0, kTs, {}));
  const C h = run_first_order(s, 0.99, 0.0, rng);
  const control::MeasuredResponse clean = control::estimate_response(s.result(), false);
  ASSERT_TRUE(s.start(300.0, kTs, {}));
  (void)run_first_order(s, 0.99, 0.2 * std::abs(h), rng);
  const control::MeasuredResponse noisy = control::estimate_response(s.result(), false);
  EXPECT_LT(noisy.plant_coherence, clean.plant_coherence);
  EXPECT_GT(noisy.plant_db_stderr, 10.0 * clean.plant_db_stderr + 1e-4);
  // The bound covers the error it describes (a generous 4 sigma).
  EXPECT_LT(std::abs(control::db(std::abs(noisy.plant)) - control::db(std::abs(h))),
            4.0 * noisy.plant_db_stderr + 1e-9);
}

TEST(MeasuredResponse, SensitivityArrangementGivesSTLG) {
  // A loop with a known L at one frequency: x = -L e, e = x + d, i = x / G.
  control::SineCorrelation c;
  c.frequency_hz = 100.0;
  c.block_samples = 100;
  c.blocks = 2;
  const C l = std::polar(1.8, -2.3);
  const C g = std::polar(2e-5, -3.0);
  const C d{0.0, -1.0};  // the excitation sin(theta)
  const C e = d / (1.0 + l);
  const C x = -l * e;
  const C i = x / g;
  for (std::uint32_t b = 0; b < c.blocks; ++b) {
    const C ch[3] = {d, x, i};
    for (std::size_t k = 0; k < 3; ++k) {
      c.cos_sum[b][k] = 0.5 * c.block_samples * ch[k].real();
      c.sin_sum[b][k] = -0.5 * c.block_samples * ch[k].imag();
    }
  }
  const control::MeasuredResponse m = control::estimate_response(c, true);
  EXPECT_NEAR(std::abs(m.sensitivity - 1.0 / (1.0 + l)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(m.complementary - l / (1.0 + l)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(m.open_loop - l), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(m.plant / g - 1.0), 0.0, 1e-12);
  EXPECT_NEAR(m.sensitivity_coherence, 1.0, 1e-12);
}

supervisor::Decision levitated() {
  supervisor::Decision d;
  d.state = supervisor::State::kLevitated;
  d.zone = control::IsoZone::kA;
  return d;
}

daemon::ExcitationPlan small_plan(double amplitude_m) {
  daemon::ExcitationPlan p;
  p.id = 7;
  p.axis_mask = 0b11;
  p.amplitude = amplitude_m;
  p.frequencies_hz[0] = 500.0;
  p.frequencies_hz[1] = 1000.0;
  p.frequency_count = 2;
  p.settings.settle_min_s = 0.0;
  p.settings.settle_periods = 2.0;
  p.settings.block_min_s = 0.0;
  p.settings.blocks = 2;
  return p;
}

TEST(ExcitationTest, RefusesOutsideLevitatedAndAboveTheLimit) {
  daemon::ExcitationTest excitation(kTs, 2, {});
  daemon::ExcitationPlanBox box;
  daemon::ExcitationRing ring;
  supervisor::Decision d = levitated();
  d.state = supervisor::State::kCompensating;
  box.write(small_plan(1e-6));
  excitation.update(&box, d, 0.0, &ring);
  daemon::ExcitationRecord r;
  ASSERT_TRUE(ring.try_pop(r));
  EXPECT_EQ(r.type, daemon::ExcitationRecord::Type::kRefused);
  EXPECT_EQ(r.why, daemon::ExcitationRecord::Why::kNotLevitated);
  box.write(small_plan(1e-3));
  excitation.update(&box, levitated(), 0.0, &ring);
  ASSERT_TRUE(ring.try_pop(r));
  EXPECT_EQ(r.why, daemon::ExcitationRecord::Why::kAmplitudeLimit);
  EXPECT_FALSE(excitation.running());
}

TEST(ExcitationTest, RunsBothAxesWithoutAllocatingAndStopsTheSamePeriod) {
  daemon::ExcitationTest excitation(kTs, 2, {});
  daemon::ExcitationPlanBox box;
  daemon::ExcitationRing ring;
  box.write(small_plan(1e-6));
  const supervisor::Decision d = levitated();
  std::size_t points = 0;
  bool finished = false;
  const test::AllocationCounter counter;
  for (int k = 0; k < 100000 && !finished; ++k) {
    excitation.update(&box, d, k * kTs, &ring);
    control::Measurement fed{};
    excitation.add_to_controller_input(fed);
    control::AxisArray x{};
    x[0] = 0.5 * fed.displacement_m[0];  // a loop with S = 1 / (1 + 1): x = -e -> e = d / 2
    x[1] = 0.5 * fed.displacement_m[1];
    control::AxisArray i{};
    excitation.record({-x[0], -x[1]}, i, k * kTs, &ring);
    daemon::ExcitationRecord r;
    while (ring.try_pop(r)) {
      if (r.type == daemon::ExcitationRecord::Type::kPoint) ++points;
      finished = finished || r.type == daemon::ExcitationRecord::Type::kFinished;
    }
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(finished);
  EXPECT_EQ(points, 4u);  // two frequencies on each of two axes

  // Started again, then the supervisor lands: nothing is added from that period on.
  box.write(small_plan(1e-6));
  excitation.update(&box, d, 0.0, &ring);
  ASSERT_TRUE(excitation.running());
  for (int k = 0; k < 3; ++k) excitation.record({}, {}, 0.0, &ring);
  supervisor::Decision landing = d;
  landing.state = supervisor::State::kLanding;
  excitation.update(&box, landing, 1.0, &ring);
  EXPECT_FALSE(excitation.running());
  control::Measurement fed{};
  excitation.add_to_controller_input(fed);
  EXPECT_EQ(fed.displacement_m[0], 0.0);
  daemon::ExcitationRecord r;
  daemon::ExcitationRecord last;
  while (ring.try_pop(r)) last = r;
  EXPECT_EQ(last.type, daemon::ExcitationRecord::Type::kStopped);
  EXPECT_EQ(last.why, daemon::ExcitationRecord::Why::kLeftLevitated);
  EXPECT_EQ(last.t_s, 1.0);
}

TEST(ExcitationTest, StopsOnZoneC) {
  daemon::ExcitationTest excitation(kTs, 2, {});
  daemon::ExcitationPlanBox box;
  daemon::ExcitationRing ring;
  box.write(small_plan(1e-6));
  supervisor::Decision d = levitated();
  excitation.update(&box, d, 0.0, &ring);
  ASSERT_TRUE(excitation.running());
  d.zone = control::IsoZone::kC;
  excitation.update(&box, d, 0.1, &ring);
  EXPECT_FALSE(excitation.running());
  EXPECT_EQ(excitation.value(), 0.0);
}

}  // namespace
}  // namespace ambd
