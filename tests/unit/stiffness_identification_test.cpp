// On-line identification of k_x and k_i (control/controllers/stiffness_identification.hpp), against
// the analytic bearing axis m x'' = k_x x + k_i i: the least-squares solve recovers the stiffness
// from exact phasors; the identifier's exact-bin Hann DFT recovers it from sampled tones with a
// large synchronous tone and an offset beside them; and the compound controller, in closed loop
// with model A under its PID at 200 Hz, identifies a plant 20 % off its design (all four sign
// combinations) within 1 % noise-free and within 3 % with the sensor noise on, adopts it for
// its stiffness compensation, and allocates nothing while doing it.
#include "control/controllers/stiffness_identification.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control/controllers/compound_controller.hpp"
#include "control/plant/point_mass_plant.hpp"
#include "paper_a_compound_params.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;
constexpr double kPi = std::numbers::pi;
constexpr double kMass = 25.98;
constexpr double kKx = 2.8e6;
constexpr double kKi = 416.0;

// The model's current-per-displacement phasor at w: I / X = -(m w^2 + k_x) / k_i.
std::complex<double> model_h(double omega, double k_x, double k_i) {
  return {-(kMass * omega * omega + k_x) / k_i, 0.0};
}

TEST(StiffnessIdentification, SolveRecoversTheStiffnessFromExactPhasors) {
  for (const double fx : {0.8, 1.0, 1.2}) {
    for (const double fi : {0.8, 1.0, 1.2}) {
      const std::vector<double> w{2 * kPi * 23.0, 2 * kPi * 83.0, 2 * kPi * 140.0};
      std::vector<std::complex<double>> h;
      for (double o : w) h.push_back(model_h(o, fx * kKx, fi * kKi));
      for (const std::size_t count : {2u, 3u}) {
        const StiffnessEstimate e =
            solve_stiffness(kMass, std::span(w).first(count), std::span(h).first(count), 0.1);
        ASSERT_TRUE(e.valid);
        EXPECT_NEAR(e.k_x_N_m / (fx * kKx), 1.0, 1e-12);
        EXPECT_NEAR(e.k_i_N_A / (fi * kKi), 1.0, 1e-12);
        EXPECT_LT(e.residual_N_m, 1e-6);
        EXPECT_LT(e.phase_residual_rad, 1e-12);
      }
    }
  }
}

TEST(StiffnessIdentification, SolveRejectsWhatTheModelCannotExplain) {
  const std::vector<double> w{2 * kPi * 23.0, 2 * kPi * 83.0};
  std::vector<std::complex<double>> h{model_h(w[0], kKx, kKi), model_h(w[1], kKx, kKi)};
  h[1] *= std::polar(1.0, 0.2);  // 11.5 deg of phase the model does not have
  EXPECT_FALSE(solve_stiffness(kMass, w, h, 0.17).valid);
  EXPECT_TRUE(solve_stiffness(kMass, w, h, 0.25).valid);
  const std::vector<double> same{w[0], w[0]};
  const std::vector<std::complex<double>> h_same{h[0], h[0]};
  EXPECT_FALSE(solve_stiffness(kMass, same, h_same, 0.17).valid);  // one equation twice
  EXPECT_FALSE(solve_stiffness(0.0, w, h, 0.17).valid);
  EXPECT_FALSE(solve_stiffness(kMass, std::span(w).first(1), std::span(h).first(1), 0.17).valid);
}

TEST(StiffnessIdentification, TestSignalProblemsAreNamed) {
  StiffnessTestSignal s;
  EXPECT_TRUE(stiffness_test_signal_problem(s, kTs).empty());
  StiffnessTestSignal close = s;
  close.frequencies_hz = {23.0, 26.0, 0.0, 0.0};  // bins 7 and 8 of 0.3 s
  EXPECT_FALSE(stiffness_test_signal_problem(close, kTs).empty());
  StiffnessTestSignal low = s;
  low.frequencies_hz = {3.0, 83.0, 0.0, 0.0};  // bin 1
  EXPECT_FALSE(stiffness_test_signal_problem(low, kTs).empty());
  StiffnessTestSignal one = s;
  one.frequency_count = 1;
  EXPECT_FALSE(stiffness_test_signal_problem(one, kTs).empty());
  StiffnessTestSignal high = s;
  high.frequencies_hz = {23.0, 2600.0, 0.0, 0.0};  // above Nyquist / 2
  EXPECT_FALSE(stiffness_test_signal_problem(high, kTs).empty());
  EXPECT_THROW(StiffnessIdentifier(kTs, 0.0), std::invalid_argument);
}

// Sampled tones that obey the model exactly, with an unbalance-like tone off any bin of the
// window and a DC offset: the exact-bin Hann DFT reads the test tones' ratio through them.
TEST(StiffnessIdentification, IdentifierReadsTheModelThroughASynchronousToneAndAnOffset) {
  const double k_x = 1.2 * kKx, k_i = 0.8 * kKi;
  StiffnessIdentifier id(kTs, kMass);
  StiffnessTestSignal s;
  ASSERT_TRUE(id.start(s, 2));
  ASSERT_EQ(id.frequencies_hz().size(), 2u);
  EXPECT_NEAR(id.frequencies_hz()[0], 70.0 / 3.0, 1e-9);  // bin 7 of 0.3 s
  EXPECT_NEAR(id.frequencies_hz()[1], 250.0 / 3.0, 1e-9);
  const std::vector<double> f{id.frequencies_hz()[0], id.frequencies_hz()[1]};
  const std::vector<std::complex<double>> x_phasor{std::polar(1.7e-6, 0.4),
                                                   std::polar(0.6e-6, -1.1)};
  AxisArray injection{};
  for (long k = 0; !id.done(); ++k) {
    ASSERT_LT(k, 10000);
    const double t = static_cast<double>(k) * kTs;
    double x = 3e-6 + 1.4e-6 * std::cos(2 * kPi * 197.3 * t);  // offset + synchronous part
    double i = 1.1 + 0.18 * std::cos(2 * kPi * 197.3 * t + 0.3);
    for (std::size_t j = 0; j < 2; ++j) {
      const double o = 2 * kPi * f[j];
      const std::complex<double> xi = x_phasor[j] * std::polar(1.0, o * t);
      x += xi.real();
      i += (xi * model_h(o, k_x, k_i)).real();
    }
    id.step(AxisArray{x, -x}, AxisArray{i, -i}, 197.3, injection);
  }
  EXPECT_FALSE(id.running());
  for (std::size_t a = 0; a < 2; ++a) {
    const StiffnessEstimate& e = id.estimate(a);
    ASSERT_TRUE(e.valid);
    EXPECT_NEAR(e.k_x_N_m / k_x, 1.0, 1e-3);
    EXPECT_NEAR(e.k_i_N_A / k_i, 1.0, 1e-3);
    EXPECT_NEAR(e.min_displacement_m, 0.6e-6, 0.6e-9);
  }
  id.step(AxisArray{}, AxisArray{}, 197.3, injection);  // done: no more test current
  for (double v : injection) EXPECT_EQ(v, 0.0);
}

TEST(StiffnessIdentification, InjectionRampsInHoldsAndRampsOut) {
  StiffnessIdentifier id(kTs, kMass);
  StiffnessTestSignal s;
  s.frequency_count = 2;
  ASSERT_TRUE(id.start(s, 2));
  double peak_settle = 0.0, peak_window = 0.0, first = 1.0;
  AxisArray injection{};
  for (long k = 0; id.running(); ++k) {
    id.step(AxisArray{1e-6, 1e-6}, AxisArray{0.01, 0.01}, 200.0, injection);
    if (k == 0) first = injection[0];
    const double v = std::abs(injection[0]);
    if (k < 1000) peak_settle = std::max(peak_settle, v);
    if (k >= 1000 && k < 4000) peak_window = std::max(peak_window, v);
    EXPECT_LE(v, 2.0 * s.amplitude_A + 1e-12);
    EXPECT_EQ(injection[2], 0.0);  // only the axes it was started on
  }
  EXPECT_EQ(first, 0.0);
  EXPECT_LT(peak_settle, peak_window);
  EXPECT_GT(peak_window, 1.8 * s.amplitude_A);  // two tones in phase now and then
}

// Model A under the compound controller's PID at 200 Hz (unbalance, runout), stepped as the
// simulator steps it (one sample of computation delay).
CompoundControllerParams paper_a_controller() {
  CompoundControllerParams p = test::paper_a_compound_params();
  p.gcm.k_x_N_m = kKx;
  p.gcm.k_i_N_A = kKi;
  p.mass_kg = kMass;
  return p;
}

struct ClosedLoop {
  ClosedLoop(double fx, double fi, bool noise, std::uint64_t seed, double speed_hz = 200.0)
      : plant(plant_params(fx, fi, noise), seed), controller(paper_a_controller()) {
    plant.place_rotor(0.0, 0.0);
    plant.set_speed_hz(speed_hz);
  }
  static plant::PointMassParams plant_params(double fx, double fi, bool noise) {
    plant::PointMassParams p;
    p.k_x_N_m = fx * kKx;
    p.k_i_N_A = fi * kKi;
    p.unbalance_eccentricity_m = 1.33e-6;
    p.runout = {{1, 0.20e-6, 0.0}, {3, 0.157e-6, 0.0}, {5, 0.090e-6, 0.0}};
    p.noise = noise ? plant::SensorNoiseParams{0.05e-6, 2e-3} : plant::SensorNoiseParams{};
    return p;
  }
  void run(long steps) {
    for (long k = 0; k < steps; ++k) {
      const Measurement m = plant.sample();
      AxisArray cmd{};
      controller.step(m, AxisArray{}, cmd);
      plant.step(kTs, delayed);
      delayed = cmd;
    }
  }
  plant::PointMassPlant plant;
  CompoundController controller;
  AxisArray delayed{};
};

TEST(StiffnessIdentification, CompoundControllerIdentifiesAndAdoptsAPlantTwentyPercentOff) {
  for (const double fx : {0.8, 1.2}) {
    for (const double fi : {0.8, 1.2}) {
      ClosedLoop loop(fx, fi, false, 3);
      loop.run(5000);  // PID steady state at 200 Hz
      ASSERT_TRUE(loop.controller.start_stiffness_identification({}));
      EXPECT_FALSE(loop.controller.enable_compensation());  // not while identifying
      EXPECT_FALSE(loop.controller.start_runout_calibration());
      loop.run(4500);
      const StiffnessIdentificationStatus& st = loop.controller.stiffness_identification_status();
      ASSERT_FALSE(st.running);
      ASSERT_EQ(st.completed, 1u);
      for (std::size_t a = 0; a < 2; ++a) {
        const StiffnessEstimate& e = st.estimates[a];
        ASSERT_TRUE(e.valid) << fx << " " << fi;
        EXPECT_NEAR(e.k_x_N_m / (fx * kKx), 1.0, 0.01) << fx << " " << fi << " axis " << a;
        EXPECT_NEAR(e.k_i_N_A / (fi * kKi), 1.0, 0.01) << fx << " " << fi << " axis " << a;
        EXPECT_LT(e.phase_residual_rad, 0.01);
        EXPECT_TRUE(st.adopted[a]);
        EXPECT_EQ(loop.controller.stiffness_compensation(a).params().k_x_N_m, e.k_x_N_m);
        EXPECT_EQ(loop.controller.stiffness_compensation(a).params().k_i_N_A, e.k_i_N_A);
      }
      EXPECT_TRUE(loop.controller.enable_compensation());
    }
  }
}

// With white noise sigma on a tone of amplitude A the phasor's relative error has a standard
// deviation of (sigma / A) sqrt(6 / N) per component (N = 3000): 0.13 % for 0.05 um on the
// 1.7 um displacement, 0.45 % for 2 mA on the 20 mA current at 23 Hz; the solve for k_i
// roughly doubles it. 3 % is about three standard deviations of the worst of them.
TEST(StiffnessIdentification, WithSensorNoiseTheEstimateStaysWithinThreePercent) {
  double worst = 0.0;
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    ClosedLoop loop(1.2, 0.8, true, seed);
    loop.run(5000);
    ASSERT_TRUE(loop.controller.start_stiffness_identification({}));
    loop.run(4500);
    const StiffnessIdentificationStatus& st = loop.controller.stiffness_identification_status();
    for (std::size_t a = 0; a < 2; ++a) {
      const StiffnessEstimate& e = st.estimates[a];
      ASSERT_TRUE(e.valid);
      worst = std::max({worst, std::abs(e.k_x_N_m / (1.2 * kKx) - 1.0),
                        std::abs(e.k_i_N_A / (0.8 * kKi) - 1.0)});
    }
  }
  EXPECT_LT(worst, 0.03);
  EXPECT_GT(worst, 1e-4);  // the noise did reach the estimate
}

TEST(StiffnessIdentification, AnImplausibleOrUnwantedEstimateIsNotAdopted) {
  StiffnessIdentificationRequest strict;
  strict.max_deviation = 0.1;  // the plant is 20 % off: refused as a failed measurement
  StiffnessIdentificationRequest report_only;
  report_only.adopt = false;
  for (const StiffnessIdentificationRequest& q : {strict, report_only}) {
    ClosedLoop loop(1.2, 1.0, false, 3);
    loop.run(2000);
    ASSERT_TRUE(loop.controller.start_stiffness_identification(q));
    loop.run(4500);
    const StiffnessIdentificationStatus& st = loop.controller.stiffness_identification_status();
    ASSERT_TRUE(st.estimates[0].valid);
    EXPECT_FALSE(st.adopted[0]);
    EXPECT_EQ(loop.controller.stiffness_compensation(0).params().k_x_N_m, kKx);
  }
}

// At 250/3 Hz the unbalance response sits on the 83.3 Hz test bin: refused, design values kept.
TEST(StiffnessIdentification, ATestFrequencyOnARotorHarmonicGivesNoEstimate) {
  for (const double speed_hz : {250.0 / 3.0, 250.0 / 9.0 + 1.0}) {  // 1x on it; 3x 1 bin off
    ClosedLoop loop(1.2, 0.8, false, 3, speed_hz);
    loop.run(5000);
    ASSERT_TRUE(loop.controller.start_stiffness_identification({}));
    loop.run(4500);
    const StiffnessIdentificationStatus& st = loop.controller.stiffness_identification_status();
    EXPECT_TRUE(st.estimates[0].rotor_harmonic_overlap) << speed_hz;
    EXPECT_FALSE(st.estimates[0].valid);
    EXPECT_FALSE(st.adopted[0]);
    EXPECT_EQ(loop.controller.stiffness_compensation(0).params().k_x_N_m, kKx);
  }
  ClosedLoop slow_roll(1.2, 0.8, false, 3, 2.0);  // 5x at 10 Hz: clear of 23.3 Hz
  slow_roll.run(5000);
  ASSERT_TRUE(slow_roll.controller.start_stiffness_identification({}));
  slow_roll.run(4500);
  const StiffnessEstimate& e = slow_roll.controller.stiffness_identification_status().estimates[0];
  EXPECT_FALSE(e.rotor_harmonic_overlap);
  ASSERT_TRUE(e.valid);
  EXPECT_NEAR(e.k_x_N_m / (1.2 * kKx), 1.0, 0.01);
  EXPECT_NEAR(e.k_i_N_A / (0.8 * kKi), 1.0, 0.01);
}

TEST(StiffnessIdentification, ControllerNamesWhatItCannotIdentify) {
  CompoundControllerParams no_mass = paper_a_controller();
  no_mass.mass_kg = 0.0;
  CompoundController c(no_mass);
  EXPECT_FALSE(c.stiffness_identification_problem({}).empty());
  EXPECT_FALSE(c.start_stiffness_identification({}));
  CompoundController ok(paper_a_controller());
  EXPECT_TRUE(ok.stiffness_identification_problem({}).empty());
  StiffnessIdentificationRequest bad;
  bad.signal.amplitude_A = -1.0;
  EXPECT_FALSE(ok.stiffness_identification_problem(bad).empty());
  EXPECT_FALSE(ok.start_stiffness_identification(bad));
  EXPECT_FALSE(ok.stiffness_identification_status().running);
  EXPECT_FALSE(ok.set_design_stiffness(0, 1e6, 0.0));
  EXPECT_FALSE(ok.set_design_stiffness(2, 1e6, 400.0));  // 2 axes
  EXPECT_TRUE(ok.set_design_stiffness(1, 3e6, 400.0));
  EXPECT_EQ(ok.stiffness_compensation(1).params().k_x_N_m, 3e6);
}

TEST(StiffnessIdentification, IdentifyingAllocatesNothing) {
  ClosedLoop loop(1.2, 0.8, true, 5);
  loop.run(100);
  const StiffnessIdentificationRequest q;
  const test::AllocationCounter counter;
  const bool started = loop.controller.start_stiffness_identification(q);
  loop.run(4600);  // through the solve at the end
  const std::size_t allocations = counter.allocations();
  EXPECT_TRUE(started);
  EXPECT_EQ(loop.controller.stiffness_identification_status().completed, 1u);
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace ambd::control
