// NotchDivergenceMonitor on a real closed loop: an AdaptiveNotch in an inline isotropic loop
// (y = d + p + noise, p_{k+1} = a p_k - g e_k, e the notch output; S(q) = (q - a)/(q - a + g),
// arg S = 58.4 deg at 200 Hz). theta = -arg S converges, theta + 180 deg diverges at the rate
// eps |S| (adaptive_notch_test checks those rates). The monitor must trip on the divergent loop
// and stay quiet on convergent ones, including noise, other tones, a disturbance step and a speed
// ramp.
#include "control/controllers/notch_divergence_monitor.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "control/controllers/adaptive_notch.hpp"

namespace ambd::control {
namespace {

using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kTs = 1e-4;
constexpr double kA = 1e-5;  // synchronous disturbance amplitude [m]
constexpr double kEps = 20.0;
constexpr double kLoopA = 0.95;
constexpr double kLoopG = 0.5;

double hz(double f) {
  return 2.0 * kPi * f;
}

cd loop_s1(double omega) {
  const cd q = std::polar(1.0, omega * kTs);
  return (q - kLoopA) / (q - kLoopA + kLoopG);
}

NotchDivergenceParams monitor_params() {
  NotchDivergenceParams p;
  p.dt_s = kTs;
  p.window_s = 0.02;
  p.growing_windows = 5;
  p.trip_growth_rate_per_s = 1.0;
  p.drift_floor_per_s = 0.05 * kEps * kA;
  p.amplitude_limit = 5.0 * kA;
  return p;
}

struct Scenario {
  double theta_offset_deg = 0.0;  // from the optimum at 200 Hz
  double seconds = 5.0;
  double noise_rms = 0.0;      // per axis [m]
  double harmonic3 = 0.0;      // 3x forward whirl amplitude [m]
  double backward = 0.0;       // 1x backward whirl (elliptic orbit) [m]
  double step_at_s = -1.0;     // disturbance becomes 2 A e^{j 1} here
  double ramp_hz_per_s = 0.0;  // speed ramp from 150 Hz (unbalance ~ speed^2) if nonzero
};

struct Outcome {
  NotchTrip trip = NotchTrip::kNone;
  double trip_time_s = -1.0;
  double amplitude_at_trip = 0.0;
  std::size_t max_growing = 0;
};

Outcome run(const Scenario& sc) {
  const double theta =
      notch_optimal_theta_rad(loop_s1(hz(200.0))) + sc.theta_offset_deg * kPi / 180.0;
  AdaptiveNotch notch({kTs, kEps, theta});
  NotchDivergenceMonitor monitor(monitor_params());
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> noise(0.0, sc.noise_rms > 0.0 ? sc.noise_rms : 1.0);
  cd p = 0.0;
  double phase = 0.0;
  Outcome out;
  const int steps = static_cast<int>(sc.seconds / kTs);
  for (int k = 0; k < steps; ++k) {
    const double t = k * kTs;
    const double omega = sc.ramp_hz_per_s != 0.0 ? hz(150.0 + sc.ramp_hz_per_s * t) : hz(200.0);
    const double scale = sc.ramp_hz_per_s != 0.0 ? std::pow(omega / hz(150.0), 2) : 1.0;
    const cd a = (sc.step_at_s >= 0.0 && t >= sc.step_at_s) ? std::polar(2.0 * kA, 1.0) : kA;
    cd y = scale * a * std::polar(1.0, phase) + p;
    y += sc.harmonic3 * std::polar(1.0, 3.0 * phase) + sc.backward * std::polar(1.0, -phase);
    if (sc.noise_rms > 0.0) y += cd(noise(rng), noise(rng));
    const AdaptiveNotchOutput o = notch.step(y.real(), y.imag(), omega);
    p = kLoopA * p - kLoopG * cd(o.e1, o.e2);
    phase += omega * kTs;
    const bool tripped = monitor.update(notch.rotor_frame_estimate());
    out.max_growing = std::max(out.max_growing, monitor.growing_count());
    if (tripped) {
      out.trip = monitor.trip();
      out.trip_time_s = t;
      out.amplitude_at_trip = notch.amplitude();
      break;
    }
  }
  return out;
}

TEST(NotchDivergenceMonitor, RejectsBadParameters) {
  NotchDivergenceParams p = monitor_params();
  p.window_s = 0.5 * kTs;
  EXPECT_THROW((NotchDivergenceMonitor(p)), std::invalid_argument);
  p = monitor_params();
  p.growing_windows = 0;
  EXPECT_THROW((NotchDivergenceMonitor(p)), std::invalid_argument);
  p = monitor_params();
  p.trip_growth_rate_per_s = 0.0;
  EXPECT_THROW((NotchDivergenceMonitor(p)), std::invalid_argument);
  p = monitor_params();
  p.amplitude_limit = std::nan("");
  EXPECT_THROW((NotchDivergenceMonitor(p)), std::invalid_argument);
  EXPECT_EQ(NotchDivergenceMonitor(monitor_params()).window_samples(), 200u);
}

// theta 180 deg from the optimum: the estimate grows at eps |S| = 4.75/s. The drift grows at that
// rate from the first window, so the monitor trips after its 5 growing windows, long before the
// amplitude limit.
TEST(NotchDivergenceMonitor, TripsOnADivergingLoop) {
  Scenario sc;
  sc.theta_offset_deg = 180.0;
  sc.noise_rms = 0.02 * kA;
  sc.harmonic3 = 0.3 * kA;
  const Outcome o = run(sc);
  EXPECT_EQ(o.trip, NotchTrip::kGrowth);
  EXPECT_GT(o.trip_time_s, 0.0);
  EXPECT_LT(o.trip_time_s, 0.2);  // 2 windows to get a first drift, 5 growing ones
  EXPECT_LT(o.amplitude_at_trip, 2.0 * kA);
  RecordProperty("trip_time_s", std::to_string(o.trip_time_s));
}

// Diverging more slowly (theta 100 deg off: 0.82/s, below the 1/s growth threshold): the growth
// rule does not count it, the amplitude limit catches it.
TEST(NotchDivergenceMonitor, SlowDivergenceTripsOnAmplitude) {
  Scenario sc;
  sc.theta_offset_deg = 100.0;
  sc.seconds = 8.0;
  const Outcome o = run(sc);
  EXPECT_EQ(o.trip, NotchTrip::kAmplitude);
  EXPECT_EQ(o.max_growing, 0u);
  // |w| ~ A |1 - e^{lambda t}| reaches 5 A after about ln(6) / 0.82 = 2.2 s.
  EXPECT_GT(o.trip_time_s, 1.5);
  EXPECT_LT(o.trip_time_s, 3.5);
}

// Converging loops must never trip: at the optimum, close to the stability edge (80 deg off:
// slow, with the slow mode rotating), with sensor noise, a 3x harmonic and an elliptic orbit
// (a backward 1x whirl), through a disturbance step and a speed ramp.
TEST(NotchDivergenceMonitor, StaysQuietOnConvergingLoops) {
  for (const double offset : {0.0, 60.0, -60.0, 80.0, -80.0}) {
    Scenario sc;
    sc.theta_offset_deg = offset;
    sc.noise_rms = 0.02 * kA;
    sc.harmonic3 = 0.3 * kA;
    sc.backward = 0.2 * kA;
    const Outcome o = run(sc);
    EXPECT_EQ(o.trip, NotchTrip::kNone) << offset << " deg, at " << o.trip_time_s << " s";
    EXPECT_LT(o.max_growing, 5u) << offset << " deg";
    RecordProperty("max_growing_" + std::to_string(static_cast<int>(offset)),
                   std::to_string(o.max_growing));
  }
  Scenario step;
  step.step_at_s = 2.0;
  step.noise_rms = 0.02 * kA;
  EXPECT_EQ(run(step).trip, NotchTrip::kNone);

  // 150 -> 300 Hz in 3 s with the unbalance growing as speed^2 (to 4 A, under the 5 A limit), theta
  // fixed: the loop stays stable at both ends, and the drift from tracking a growing target grows
  // at about 2 Omega'/Omega < 1/s.
  EXPECT_GT(notch_phase_margin_rad(loop_s1(hz(150.0)), notch_optimal_theta_rad(loop_s1(hz(200.0)))),
            0.3);
  EXPECT_GT(notch_phase_margin_rad(loop_s1(hz(300.0)), notch_optimal_theta_rad(loop_s1(hz(200.0)))),
            0.3);
  Scenario ramp;
  ramp.ramp_hz_per_s = 50.0;
  ramp.seconds = 3.0;
  ramp.noise_rms = 0.02 * kA;
  ramp.harmonic3 = 0.3 * kA;
  const Outcome o = run(ramp);
  EXPECT_EQ(o.trip, NotchTrip::kNone) << "at " << o.trip_time_s << " s";
}

TEST(NotchDivergenceMonitor, NonFiniteTripsAndResetClears) {
  NotchDivergenceMonitor monitor(monitor_params());
  EXPECT_FALSE(monitor.update({kA, 0.0}));
  EXPECT_TRUE(monitor.update({std::nan(""), 0.0}));
  EXPECT_EQ(monitor.trip(), NotchTrip::kNonFinite);
  EXPECT_TRUE(monitor.update({0.0, 0.0}));  // latched
  monitor.reset();
  EXPECT_FALSE(monitor.tripped());
  EXPECT_EQ(monitor.drift_per_s(), 0.0);
}

// The drift arithmetic on a synthetic estimate: w = c e^{s t} grows at s, so the windowed mean's
// difference grows at exactly s per second and D_n = |c| s e^{s t_n} (s window_s << 1).
TEST(NotchDivergenceMonitor, MeasuresTheGrowthRateOfTheDrift) {
  NotchDivergenceParams p = monitor_params();
  p.amplitude_limit = INFINITY;
  p.growing_windows = 16;
  NotchDivergenceMonitor monitor(p);
  const double s = 3.0;
  for (int k = 0; k < 2000; ++k) monitor.update(std::polar(kA * std::exp(s * k * kTs), 0.4));
  EXPECT_NEAR(monitor.growth_rate_per_s(), s, 1e-9);
  EXPECT_EQ(monitor.growing_count(), 8u);  // 10 windows: the first two only set up the drift
  const double mid_of_last = (2000 - 100) * kTs;
  EXPECT_NEAR(monitor.drift_per_s(), kA * s * std::exp(s * (mid_of_last - 0.01)), 0.01 * kA * s);
}

}  // namespace
}  // namespace ambd::control
