// The live gain-change check (control/design/gain_change_validator.hpp) on the shipped compound
// controller and model A at 200 Hz.
#include "control/design/gain_change_validator.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "control/design/harmonic_stability.hpp"
#include "daemon/sim/harmonic_analysis.hpp"
#include "daemon/sim/scenario.hpp"
#include "tests/repo_path.hpp"

namespace ambd::control {
namespace {

constexpr double kRad = std::numbers::pi / 180.0;

const daemon::HarmonicModel& shipped() {
  static const daemon::HarmonicModel m = daemon::harmonic_model(
      sim::load_scenario(ambd::test::repo_path("config/scenarios/paper_a_compound_200hz.json")));
  return m;
}

GainChangeVerdict check(const GainChange& c, double speed_hz = 200.0) {
  return validate_gain_change(shipped().plant, shipped().design, speed_hz, c);
}

TEST(GainChangeValidator, AcceptsTheShippedDesign) {
  const GainChangeVerdict v = check({});
  EXPECT_TRUE(v.accepted) << v.reason;
  EXPECT_LT(v.spectral_radius, 1.0);
  // compound_paper_a.json: K_rc 0.0101 A/A is half the sampled small-gain bound 0.0202 A/A.
  EXPECT_NEAR(v.gain_bound_A_per_A, 0.0202, 0.0004);
  EXPECT_TRUE(v.condition.empty());
}

TEST(GainChangeValidator, RefusesAGainAboveTheBoundWithHowMuch) {
  GainChange c;
  c.rc_gain_A_per_A = 0.03;
  const GainChangeVerdict v = check(c);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.condition, "(32)");
  EXPECT_NEAR(v.margin, v.gain_bound_A_per_A / 0.03, 1e-12);
  EXPECT_LT(v.margin, 1.0);
  EXPECT_NE(v.reason.find("exceeds"), std::string::npos) << v.reason;
  // (32) bounds the RC loop with the PID alone; with the notch and G_cm in the loop it is not
  // sufficient: just below it the eigenvalues refuse (a mode at 1x), at 0.6 of it they accept.
  c.rc_gain_A_per_A = 0.95 * v.gain_bound_A_per_A;
  EXPECT_EQ(check(c).condition, "eigenvalues") << check(c).reason;
  c.rc_gain_A_per_A = 0.6 * v.gain_bound_A_per_A;
  EXPECT_TRUE(check(c).accepted) << check(c).reason;
  // A stricter limit refuses it.
  GainChangeLimits strict;
  strict.max_gain_fraction = 0.5;
  EXPECT_EQ(validate_gain_change(shipped().plant, shipped().design, 200.0, c, strict).condition,
            "(32)");
}

TEST(GainChangeValidator, RefusesTheLiteralPaperThetaByTheEigenvalues) {
  GainChange c;
  c.theta_rad = -170.0 * kRad;  // the paper's value without its 180 deg sign shift
  const GainChangeVerdict v = check(c);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.condition, "eigenvalues");
  EXPECT_GT(v.spectral_radius, 1.0);
  EXPECT_NEAR(v.margin, 1.0 - v.spectral_radius, 1e-15);
}

TEST(GainChangeValidator, RefusesAThetaNextToTheStabilityEdge) {
  ThetaScanOptions o;
  o.grid_deg = 10.0;
  const ThetaStability t = theta_stability(shipped().plant, shipped().design, 200.0, o);
  ASSERT_EQ(t.stable.size(), 1u);
  GainChange c;
  c.theta_rad = (t.stable[0].to_deg - 2.0) * kRad;  // stable, 2 deg from the edge
  const GainChangeVerdict v = check(c);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.condition, "theta margin");
  c.theta_rad = (t.stable[0].to_deg - 8.0) * kRad;
  EXPECT_TRUE(check(c).accepted) << check(c).reason;
  c.theta_rad = t.theta_deg * kRad;
  EXPECT_TRUE(check(c).accepted);
}

TEST(GainChangeValidator, RefusesUnusableValues) {
  GainChange c;
  c.eps_rad_s = -1.0;
  EXPECT_EQ(check(c).condition, "values");
  c.eps_rad_s = 1e4;  // eps Ts > 0.5
  EXPECT_EQ(check(c).condition, "values");
  c = {};
  c.rc_gain_A_per_A = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(check(c).condition, "values");
  c = {};
  c.theta_rad = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check(c).condition, "values");
  EXPECT_EQ(check({}, 0.0).condition, "values");
  c = {};
  c.conical_theta_rad = 0.5;  // one plane has no conical mode
  EXPECT_EQ(check(c).condition, "values");
}

TEST(GainChangeValidator, EpsChangeIsCheckedByTheEigenvalues) {
  // A larger eps moves the notch's mode further: the loop stays stable at the shipped theta for
  // eps 200 rad/s, and the verdict reports the first-order margin of (36).
  GainChange c;
  c.eps_rad_s = 200.0;
  const GainChangeVerdict v = check(c);
  EXPECT_TRUE(v.accepted) << v.reason;
  EXPECT_GT(v.first_order_margin_deg, 0.0);
}

// Model C's modal notch (compound_paper_a_rotor.json): each phase is checked on its own mode's
// loop at the present speed. At 200 Hz the eigenvalue intervals are translational [-189.5, -18.8]
// and conical [-47.7, 95.1] deg (docs/stability.md).
std::vector<ModeUnderChange> model_c_modes(double speed_hz) {
  static const daemon::HarmonicModel m = daemon::harmonic_model(
      sim::load_scenario(ambd::test::repo_path("config/scenarios/model_c_compound_200hz.json")));
  std::vector<ModeUnderChange> modes;
  for (const daemon::HarmonicMode& mode : m.modes) {
    modes.push_back({mode.name, mode.plant_at(speed_hz), mode.design});
  }
  return modes;
}

TEST(GainChangeValidator, ModalNotchPhasesAreCheckedOnTheirOwnModes) {
  const std::vector<ModeUnderChange> modes = model_c_modes(200.0);
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_TRUE(validate_modal_gain_change(modes, 200.0, {}).accepted);
  GainChange c;
  c.theta_rad = -60.0 * kRad;
  c.conical_theta_rad = 60.0 * kRad;
  const GainChangeVerdict ok = validate_modal_gain_change(modes, 200.0, c);
  EXPECT_TRUE(ok.accepted) << ok.reason;
  // A conical phase that the translational mode would take is refused on the conical mode.
  c.conical_theta_rad = -100.0 * kRad;
  GainChangeVerdict v = validate_modal_gain_change(modes, 200.0, c);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.condition, "eigenvalues");
  EXPECT_EQ(v.reason.rfind("conical mode: ", 0), 0u) << v.reason;
  // And the other way round.
  c.theta_rad = 30.0 * kRad;
  c.conical_theta_rad.reset();
  v = validate_modal_gain_change(modes, 200.0, c);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.reason.rfind("translational mode: ", 0), 0u) << v.reason;
  // Near the conical edge: stable, but not 5 deg inside.
  c = {};
  c.conical_theta_rad = 93.0 * kRad;
  EXPECT_EQ(validate_modal_gain_change(modes, 200.0, c).condition, "theta margin");
  // K_rc: the eigenvalues decide ((32) is far too conservative on the conical channel).
  c = {};
  c.rc_gain_A_per_A = 0.05;
  v = validate_modal_gain_change(modes, 200.0, c);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.condition, "eigenvalues") << v.reason;
  EXPECT_EQ(validate_modal_gain_change(std::span(modes).first(1), 200.0, {}).condition, "values");
}

}  // namespace
}  // namespace ambd::control
