// Paper B's decoupling controller in closed loop with model B (one sample of computation
// delay, as `ambd simulate` runs it): decoupling on the nominal plant, the model deliberately
// wrong, the guards, and the PID fallback.
#include "control/controllers/decoupled_lqr_controller.hpp"
#include "control/design/decoupled_lqr_design.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "control/plant/hybrid_bearing.hpp"
#include "control/plant/model_b.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;
constexpr double kUm = 1e-6;

PidGains paper_b_pid() {
  PidGains g;
  g.kp_A_per_m = 3285.714285714286;
  g.ti_s = 142.85714285714286;
  g.td_s = 0.0037;
  g.tf_s = 0.00026;
  g.output_limit_A = 2.0;
  return g;
}
const AxisArray kGravityBias{0.0, 0.17, 0.0, 0.0};

DecoupledLqrController decoupled(double disturbance_bandwidth_rad_s = 0.0,
                                 LqrForm form = LqrForm::kDiscrete) {
  DecoupledLqrParams p;
  p.form = form;
  p.disturbance_bandwidth_rad_s = disturbance_bandwidth_rad_s;
  return make_decoupled_lqr_controller(p, paper_b_pid(), kGravityBias, kTs);
}

// The passive-stiffness perturbation is 10 % of the nominal negative stiffness k_x(0, 0)
// (the nominal k_pr is 0, so 10 % of it would be no perturbation at all).
double nominal_kx() {
  const plant::HybridBearing b{plant::HybridBearingParams{}};
  return b.coefficients(0.0, 0.0).x.displacement_N_per_m;
}

plant::ModelBParams perturbed(int mmf, int gap, int inductance, int passive) {
  plant::ModelBParams p;
  p.bearing.coercivity_A_per_m *= 1.0 + 0.1 * mmf;
  p.bearing.air_gap_m *= 1.0 + 0.1 * gap;
  p.bearing.coil_inductance_H *= 1.0 + 0.1 * inductance;
  p.bearing.passive_stiffness_N_per_m = 0.1 * passive * nominal_kx();
  return p;
}

struct Outcome {
  double y_excursion_m = 0.0;  // max |y - y before the step| after it
  double x_peak_m = 0.0;
  double x_final_m = 0.0;
  bool finite = true;
  int touchdowns = 0;
};

// Levitated in the plant's equilibrium at the centre; 0.1 s to settle (the controller meets a
// plant it does not know), then an x reference step or sine for `seconds`.
Outcome run(plant::ModelBParams plant_params, Controller& c, double step_m, double sine_m = 0.0,
            double seconds = 0.15, bool noise = false) {
  if (!noise) plant_params.noise = {0.0, 0.0};
  plant::ModelBPlant plant(plant_params, 7);
  EXPECT_TRUE(plant.place_rotor_in_equilibrium(0.0, 0.0));
  c.reset();
  AxisArray command{};
  AxisArray applied{plant.state()(2), plant.state()(5), 0.0, 0.0};
  Outcome o;
  const int settle = 1000;
  const int total = settle + static_cast<int>(std::lround(seconds / kTs));
  double y_before = 0.0;
  for (int k = 0; k < total; ++k) {
    const Measurement m = plant.sample();
    const double t = (k - settle) * kTs;
    AxisArray ref{};
    if (k >= settle) ref[0] = step_m + sine_m * std::sin(2 * 3.141592653589793 * 5.0 * t);
    c.step(m, ref, command);
    for (double u : command) o.finite = o.finite && std::isfinite(u);
    plant.step(kTs, applied);
    applied = command;
    if (k == settle - 1) y_before = plant.state()(3);
    if (k >= settle) {
      o.y_excursion_m = std::max(o.y_excursion_m, std::abs(plant.state()(3) - y_before));
      o.x_peak_m = std::max(o.x_peak_m, plant.state()(0));
    }
  }
  o.x_final_m = plant.state()(0);
  o.touchdowns = plant.touchdowns();
  o.finite = o.finite && plant.finite();
  return o;
}

// Nominal plant, no noise: the inverse cancels the coupling (the ideal inverse gives 0; what
// remains is sampling). The PID on the same plant: the paper's 21.3 um.
TEST(DecoupledLqrController, DecouplesTheNominalPlant) {
  DecoupledLqrController dec = decoupled();
  PidController pid(2, paper_b_pid(), kTs);
  ASSERT_TRUE(pid.set_bias(kGravityBias));
  const Outcome d = run(plant::ModelBParams{}, dec, 40 * kUm);
  const Outcome p = run(plant::ModelBParams{}, pid, 40 * kUm);
  ASSERT_TRUE(d.finite && p.finite);
  EXPECT_GT(p.y_excursion_m, 15 * kUm);
  EXPECT_LT(d.y_excursion_m, 0.01 * kUm);
  EXPECT_LT(d.y_excursion_m, 1e-3 * p.y_excursion_m);
  // x itself: no overshoot to speak of (two real LQR poles), on target.
  EXPECT_LT(d.x_peak_m, 40.5 * kUm);
  EXPECT_NEAR(d.x_final_m, 40 * kUm, 0.01 * kUm);
  EXPECT_EQ(d.touchdowns, 0);
  EXPECT_FALSE(dec.health().fallback_recommended());
  EXPECT_EQ(dec.health().guarded_periods, 0u);
  EXPECT_EQ(dec.health().rejected_periods, 0u);
}

// The paper's continuous design, applied to the state predicted over the delay, decouples too.
TEST(DecoupledLqrController, ContinuousFormDecouplesTheNominalPlant) {
  DecoupledLqrController dec = decoupled(0.0, LqrForm::kContinuous);
  const Outcome d = run(plant::ModelBParams{}, dec, 40 * kUm);
  ASSERT_TRUE(d.finite);
  EXPECT_LT(d.y_excursion_m, 0.01 * kUm);
  EXPECT_NEAR(d.x_final_m, 40 * kUm, 0.01 * kUm);
}

// The model deliberately wrong (+10 % PM coercivity, -10 % air gap, +10 % inductance, passive
// stiffness +10 % of k_x: the case with the largest static error). Without the disturbance
// estimate the stiffness error leaves x off target and y off centre (which turns x moves into
// y moves again); the cross-talk is still a few per cent of the PID's. With it, x is on target
// and the cross-talk drops further.
TEST(DecoupledLqrController, ModelErrorIsAbsorbedByTheDisturbanceEstimate) {
  const plant::ModelBParams wrong = perturbed(+1, -1, +1, +1);
  PidController pid(2, paper_b_pid(), kTs);
  ASSERT_TRUE(pid.set_bias(kGravityBias));
  const Outcome p = run(wrong, pid, 40 * kUm);
  DecoupledLqrController inverse_only = decoupled(0.0);
  const Outcome d0 = run(wrong, inverse_only, 40 * kUm);
  DecoupledLqrController with_dob = decoupled(300.0);
  const Outcome d1 = run(wrong, with_dob, 40 * kUm);
  ASSERT_TRUE(p.finite && d0.finite && d1.finite);
  EXPECT_GT(std::abs(d0.x_final_m - 40 * kUm), 0.03 * 40 * kUm);  // the model error shows
  EXPECT_NEAR(d1.x_final_m, 40 * kUm, 0.005 * 40 * kUm);          // and is removed
  EXPECT_GT(p.y_excursion_m, 20 * kUm);
  EXPECT_LT(d0.y_excursion_m, 0.5 * kUm);  // PID on the nominal plant: 21.3 um
  EXPECT_LT(d1.y_excursion_m, 0.25 * d0.y_excursion_m);
}

// The 18 um, 5 Hz x sine on every sign combination of the +-10 % errors, with the disturbance
// estimate: the y cross-talk stays under 5 % of the PID's on the same plant (noise-free: the
// coupling alone; the ambd simulate test and docs/results/paper_b.md include noise).
TEST(DecoupledLqrController, SineCrossTalkStaysUnderFivePercentOfPidOnEveryPerturbation) {
  DecoupledLqrController dec = decoupled(300.0);
  PidController pid(2, paper_b_pid(), kTs);
  ASSERT_TRUE(pid.set_bias(kGravityBias));
  double worst = 0.0;
  for (int s : {-1, 1}) {
    for (int g : {-1, 1}) {
      for (int k : {-1, 1}) {
        const plant::ModelBParams wrong = perturbed(s, g, 1, k);
        const Outcome d = run(wrong, dec, 0.0, 18 * kUm, 0.2);
        const Outcome p = run(wrong, pid, 0.0, 18 * kUm, 0.2);
        ASSERT_TRUE(d.finite && p.finite);
        worst = std::max(worst, d.y_excursion_m / p.y_excursion_m);
      }
    }
  }
  EXPECT_LT(worst, 0.05);
}

TEST(DecoupledLqrController, NonFiniteSampleHoldsTheLastOutputAndIsReported) {
  DecoupledLqrController dec = decoupled();
  plant::ModelBParams mp;
  mp.noise = {0.0, 0.0};
  plant::ModelBPlant plant(mp, 1);
  ASSERT_TRUE(plant.place_rotor_in_equilibrium(0.0, 0.0));
  AxisArray out{};
  AxisArray applied{plant.state()(2), plant.state()(5), 0.0, 0.0};
  for (int k = 0; k < 200; ++k) {
    dec.step(plant.sample(), AxisArray{}, out);
    plant.step(kTs, applied);
    applied = out;
  }
  const AxisArray last = out;
  Measurement bad = plant.sample();
  bad.displacement_m[1] = std::nan("");
  dec.step(bad, AxisArray{}, out);
  EXPECT_EQ(out, last);
  EXPECT_TRUE(dec.health().non_finite);
  EXPECT_TRUE(dec.health().fallback_recommended());
  EXPECT_EQ(dec.health().rejected_periods, 1u);
  Measurement bad_current = plant.sample();
  bad_current.current_A[0] = std::numeric_limits<double>::infinity();
  dec.step(bad_current, AxisArray{}, out);
  EXPECT_EQ(out, last);
  AxisArray bad_ref{};
  bad_ref[0] = std::nan("");
  dec.step(plant.sample(), bad_ref, out);
  EXPECT_EQ(out, last);
  EXPECT_EQ(dec.health().rejected_periods, 3u);
  // A good sample again: normal operation, the loop still holds the rotor.
  for (int k = 0; k < 500; ++k) {
    plant.step(kTs, applied);
    dec.step(plant.sample(), AxisArray{}, out);
    applied = out;
  }
  EXPECT_FALSE(dec.health().non_finite);
  EXPECT_LT(std::abs(plant.state()(0)) + std::abs(plant.state()(3)), 1 * kUm);
}

// A corrupt position near the pole face (beyond the touchdown ring: the rotor cannot be there)
// sends the inverse into its determinant guard: bounded, limited output, and the health flag.
TEST(DecoupledLqrController, DeterminantGuardIsReportedAndTheOutputStaysLimited) {
  DecoupledLqrController dec = decoupled();
  Measurement m;
  m.current_A = {0.0, 0.17, 0.0, 0.0};
  AxisArray out{};
  dec.step(m, AxisArray{}, out);
  EXPECT_FALSE(dec.health().determinant_guarded);
  for (int k = 0; k < 5; ++k) {
    m.displacement_m[0] = 0.199e-3;
    dec.step(m, AxisArray{}, out);
  }
  EXPECT_TRUE(dec.health().determinant_guarded);
  EXPECT_TRUE(dec.health().fallback_recommended());
  EXPECT_GE(dec.health().guarded_periods, 1u);
  for (std::size_t a = 0; a < kMaxAxes; ++a) {
    EXPECT_TRUE(std::isfinite(out[a]));
    EXPECT_LE(std::abs(out[a]), 2.0);
  }
  EXPECT_EQ(out[2], 0.0);
  EXPECT_EQ(out[3], 0.0);
}

// The fallback PID runs in the shadow and tracks the applied current: switching to it is
// bumpless, and it then holds the rotor on its own.
TEST(DecoupledLqrController, FallbackTracksAndTakesOverBumplessly) {
  DecoupledLqrController dec = decoupled();
  plant::ModelBParams mp;
  mp.noise = {0.0, 0.0};
  plant::ModelBPlant plant(mp, 1);
  ASSERT_TRUE(plant.place_rotor_in_equilibrium(0.0, 0.0));
  AxisArray out{};
  AxisArray applied{plant.state()(2), plant.state()(5), 0.0, 0.0};
  const AxisArray ref{10 * kUm, 0.0, 0.0, 0.0};
  for (int k = 0; k < 500; ++k) {
    dec.step(plant.sample(), ref, out);
    plant.step(kTs, applied);
    applied = out;
    for (std::size_t a = 0; a < 2; ++a) {
      EXPECT_NEAR(dec.fallback().axis(a).output_A() + kGravityBias[a], out[a], 1e-12);
    }
  }
  const AxisArray last = out;
  PidController& pid = dec.fallback();
  AxisArray fallback_out{};
  pid.step(plant.sample(), ref, fallback_out);
  for (std::size_t a = 0; a < 2; ++a) EXPECT_NEAR(fallback_out[a], last[a], 0.01);
  plant.step(kTs, applied);
  applied = fallback_out;
  for (int k = 0; k < 2000; ++k) {
    pid.step(plant.sample(), ref, fallback_out);
    plant.step(kTs, applied);
    applied = fallback_out;
  }
  EXPECT_TRUE(plant.finite());
  EXPECT_EQ(plant.touchdowns(), 0);
  EXPECT_LT(std::abs(plant.state()(3)), 20 * kUm);
}

TEST(DecoupledLqrController, LimitsTheOutputAndReportsSaturation) {
  DecoupledLqrParams p;
  p.output_limit_A = 0.5;
  DecoupledLqrController dec = make_decoupled_lqr_controller(p, paper_b_pid(), kGravityBias, kTs);
  Measurement m;
  m.current_A = {0.0, 0.17, 0.0, 0.0};
  AxisArray out{};
  dec.step(m, AxisArray{}, out);
  const AxisArray far{90 * kUm, 0.0, 0.0, 0.0};
  dec.step(m, far, out);
  EXPECT_DOUBLE_EQ(out[0], 0.5);
  EXPECT_TRUE(dec.health().saturated);
  EXPECT_FALSE(dec.health().fallback_recommended());
  EXPECT_EQ(dec.health().saturated_periods, 1u);
  dec.reset();
  EXPECT_EQ(dec.health().saturated_periods, 0u);
}

TEST(DecoupledLqrController, RejectsUnusableParameters) {
  DecoupledLqrParams p;
  p.output_limit_A = 0.0;
  EXPECT_THROW((void)make_decoupled_lqr_controller(p, paper_b_pid(), kGravityBias, kTs),
               std::invalid_argument);
  DecoupledLqrParams q;
  q.delay_samples = 9;
  EXPECT_THROW((void)make_decoupled_lqr_controller(q, paper_b_pid(), kGravityBias, kTs),
               std::invalid_argument);
  DecoupledLqrParams r;
  r.observer_bandwidth_rad_s = -1.0;
  EXPECT_THROW((void)make_decoupled_lqr_controller(r, paper_b_pid(), kGravityBias, kTs),
               std::invalid_argument);
}

}  // namespace
}  // namespace ambd::control
