// The modal reduction of a two-plane rotor (control/design/modal_reduction.hpp) against analytic
// channels, and the per-mode harmonic analysis of model C (daemon/sim/harmonic_analysis.hpp).
#include "control/design/modal_reduction.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include "control/controllers/compound_controller.hpp"
#include "control/design/harmonic_stability.hpp"
#include "control/plant/rigid_rotor_plant.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/plant_factory.hpp"
#include "daemon/sim/harmonic_analysis.hpp"
#include "daemon/sim/scenario.hpp"
#include "tests/repo_path.hpp"

namespace ambd::control {
namespace {

using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;

cd response(const AxisChannel& ch, const Eigen::RowVectorXcd& c, cd s) {
  const Eigen::MatrixXcd si = s * Eigen::MatrixXcd::Identity(ch.a.rows(), ch.a.cols()) - ch.a;
  return (c * si.partialPivLu().solve(ch.b))(0);
}

plant::LinearModel rotor(double speed_hz, double polar_inertia = 0.84, double k_x_b = 2.8e6) {
  plant::RigidRotorParams p;
  p.polar_inertia_kg_m2 = polar_inertia;
  p.bearings[1].k_x_N_m = k_x_b;
  return plant::RigidRotorPlant(p, 1).linearised(speed_hz);
}

// Model C's modes by hand (rigid_rotor_plant.hpp's equations with i_A = +-i_B = i):
//   m x'' = 2 k_x x + 2 k_i i,   J_r s'' - j J_z W s' = 2 l_m^2 k_x s + 2 l_m k_i i  (s = a + j b),
// sensed (A + B) / 2 = x and (A - B) / 2 = l_s s, the current behind the amplifier lag.
cd amplifier(cd s) {
  return 1.0 / (s / 3640.0 + 1.0);
}
cd translational(cd s) {
  return 2.0 * 416.0 / (25.98 * s * s - 2.0 * 2.8e6) * amplifier(s);
}
cd conical(cd s, double speed_hz, double polar_inertia = 0.84) {
  const double lm = 0.123, ls = 0.168;
  const double gyro = polar_inertia * 2.0 * kPi * speed_hz;
  return 2.0 * lm * ls * 416.0 / (0.64 * s * s - cd(0.0, 1.0) * gyro * s - 2.0 * 2.8e6 * lm * lm) *
         amplifier(s);
}

TEST(ModalReduction, ModesOfTheGyroscopicRotorAreTheHandChannels) {
  const plant::LinearModel m = rotor(200.0);
  const ModalChannel t = modal_channel(m, RotorMode::kTranslational);
  const ModalChannel c = modal_channel(m, RotorMode::kConical);
  EXPECT_EQ(t.channel.a.rows(), 3);  // x, x', i of the complex plane signal
  EXPECT_EQ(c.channel.a.rows(), 3);
  EXPECT_LT(t.off_mode_coupling, 1e-12);
  EXPECT_LT(c.off_mode_coupling, 1e-12);
  for (double w : {5.0, 700.0, 2500.0, 9000.0, -700.0, -2500.0, -9000.0}) {
    const cd s(0.0, w);
    SCOPED_TRACE(w);
    EXPECT_LT(std::abs(response(t.channel, t.channel.c_x, s) - translational(s)),
              1e-9 * std::abs(translational(s)));
    EXPECT_LT(std::abs(response(c.channel, c.channel.c_x, s) - conical(s, 200.0)),
              1e-9 * std::abs(conical(s, 200.0)));
    EXPECT_LT(std::abs(response(c.channel, c.channel.c_i, s) - amplifier(s)), 1e-9);
  }
  // The conical channel is complex: forward and backward whirl differ.
  const cd fwd = response(c.channel, c.channel.c_x, cd(0.0, 2500.0));
  const cd bwd = response(c.channel, c.channel.c_x, cd(0.0, -2500.0));
  EXPECT_GT(std::abs(fwd - std::conj(bwd)), 0.1 * std::abs(fwd));
}

TEST(ModalReduction, WithoutGyroscopicsBothModesAreRealChannels) {
  // At rest the gyroscopic term J_z W is zero; a polar inertia of 1e-9 makes it negligible.
  for (const plant::LinearModel& m : {rotor(0.0), rotor(200.0, 1e-9)}) {
    for (RotorMode mode : {RotorMode::kTranslational, RotorMode::kConical}) {
      const AxisChannel ch = modal_channel(m, mode).channel;
      for (double w : {50.0, 1500.0, 6000.0}) {
        const cd fwd = response(ch, ch.c_x, cd(0.0, w));
        const cd bwd = response(ch, ch.c_x, cd(0.0, -w));
        EXPECT_LT(std::abs(fwd - std::conj(bwd)), 1e-8 * std::abs(fwd)) << w;
      }
    }
  }
  // The translational mode does not see J_z or the speed.
  const AxisChannel spun = modal_channel(rotor(300.0), RotorMode::kTranslational).channel;
  const AxisChannel still = modal_channel(rotor(0.0, 1e-9), RotorMode::kTranslational).channel;
  for (double w : {50.0, -1500.0, 6000.0}) {
    const cd s(0.0, w);
    EXPECT_LT(std::abs(response(spun, spun.c_x, s) - response(still, still.c_x, s)),
              1e-9 * std::abs(translational(s)));
  }
}

TEST(ModalReduction, StaticStiffnessOfTheModes) {
  // At DC the gyroscopic term vanishes: x / i = -k_i / k_x, (A - B) / 2 per i = -l_s k_i / (l_m
  // k_x) (the tilt's stiffness 2 l_m^2 k_x against the moment 2 l_m k_i, seen at l_s).
  const plant::LinearModel m = rotor(250.0);
  const AxisChannel t = modal_channel(m, RotorMode::kTranslational).channel;
  const AxisChannel c = modal_channel(m, RotorMode::kConical).channel;
  const double kt = -416.0 / 2.8e6;
  const double kc = -0.168 * 416.0 / (0.123 * 2.8e6);
  EXPECT_LT(std::abs(response(t, t.c_x, 0.0) - kt), 1e-12 * std::abs(kt));
  EXPECT_LT(std::abs(response(c, c.c_x, 0.0) - kc), 1e-12 * std::abs(kc));
}

TEST(ModalReduction, RefusesAsymmetricBearings) {
  const plant::LinearModel m = rotor(200.0, 0.84, 2.6e6);
  try {
    (void)modal_channel(m, RotorMode::kConical);
    FAIL() << "an asymmetric rotor was reduced";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mirror-symmetric"), std::string::npos) << e.what();
  }
  // A single plane (2 axes) is not a two-plane rotor.
  plant::LinearModel two = m;
  two.b = m.b.leftCols(2);
  two.c = m.c.topRows(2);
  EXPECT_THROW((void)modal_channel(two, RotorMode::kTranslational), std::invalid_argument);
}

// Two copies of model A's plane side by side (no coupling): both modes are model A's plane, and
// with the plane's theta on both the modal loop is the per-plane loop.
TEST(ModalReduction, TwoDecoupledPlanesReproduceThePlaneAnalysis) {
  const sim::Scenario s =
      sim::load_scenario(ambd::test::repo_path("config/scenarios/paper_a_compound_200hz.json"));
  const daemon::HarmonicModel plane = daemon::harmonic_model(s);
  const plant::LinearModel one = daemon::linearisable(*s.plant)->linearised(0.0);
  const Eigen::Index n = one.a.rows();
  plant::LinearModel two;
  two.a = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  two.b = Eigen::MatrixXd::Zero(2 * n, 4);
  two.c = Eigen::MatrixXd::Zero(4, 2 * n);
  two.d = Eigen::MatrixXd::Zero(4, 4);
  for (int k = 0; k < 2; ++k) {
    two.a.block(k * n, k * n, n, n) = one.a;
    two.b.block(k * n, 2 * k, n, 2) = one.b;
    two.c.block(2 * k, k * n, 2, n) = one.c;
  }
  const double ts = s.control_period_s();
  for (RotorMode mode : {RotorMode::kTranslational, RotorMode::kConical}) {
    SCOPED_TRACE(rotor_mode_name(mode));
    const SampledAxisPlant p = sample_modal_plant(two, mode, ts);
    ASSERT_EQ(p.a.rows(), plane.plant.a.rows());
    for (double speed_hz : {60.0, 200.0}) {
      const PlaneClosedLoop modal(p, plane.design, speed_hz);
      const PlaneClosedLoop single(plane.plant, plane.design, speed_hz);
      for (double theta_deg : {-150.0, -60.0, 20.0}) {
        const double th = theta_deg * kPi / 180.0;
        EXPECT_NEAR(modal.spectral_radius(th), single.spectral_radius(th), 1e-9) << theta_deg;
      }
      EXPECT_LT(std::abs(modal.notch_sensitivity() - single.notch_sensitivity()), 1e-9);
    }
  }
}

CompoundControllerParams four_axes(bool modal) {
  CompoundControllerParams p;
  p.axes = 4;
  p.pid = {30000.0, 0.15, 0.0023333, 5e-7, 4.0};
  p.modal_notch = modal;
  p.notch.theta_rad = -1.0;
  p.conical_theta_rad = 0.5;
  p.gcm.k_x_N_m = 2.8e6;
  p.bearing_mix_own = 0.5 * (1.0 + 0.123 / 0.168);
  p.bearing_mix_other = 0.5 * (1.0 - 0.123 / 0.168);
  return p;
}

TEST(ModalHarmonicDesign, EachModeItsPhaseAndBearingMix) {
  const CompoundController c(four_axes(true));
  const HarmonicDesign t = modal_harmonic_design(c, 1, RotorMode::kTranslational);
  const HarmonicDesign k = modal_harmonic_design(c, 1, RotorMode::kConical);
  EXPECT_DOUBLE_EQ(t.theta_rad, -1.0);
  EXPECT_DOUBLE_EQ(k.theta_rad, 0.5);
  EXPECT_NEAR(t.gcm_params.k_x_N_m, 2.8e6, 1e-6);
  EXPECT_NEAR(k.gcm_params.k_x_N_m, 2.8e6 * 0.123 / 0.168, 1e-6);
  // One notch per bearing plane on 4 axes: one phase for both modes, refused.
  const CompoundController planes(four_axes(false));
  EXPECT_THROW((void)modal_harmonic_design(planes, 1, RotorMode::kTranslational),
               std::invalid_argument);
}

// Model C's shipped controller (config/controllers/compound_paper_a_rotor.json): at 200 Hz both
// modes are stable at their shipped phases, and the analysis finds a stable interval around each.
TEST(ModalHarmonicAnalysis, ModelCShippedPhasesAreStableAt200Hz) {
  const daemon::HarmonicModel m = daemon::harmonic_model(
      sim::load_scenario(ambd::test::repo_path("config/scenarios/model_c_compound_200hz.json")));
  ASSERT_TRUE(m.modal());
  ASSERT_EQ(m.modes.size(), 2u);
  ThetaScanOptions o;
  o.grid_deg = 15.0;
  const double shipped_deg[] = {-100.0, 30.0};
  for (std::size_t k = 0; k < 2; ++k) {
    const daemon::HarmonicMode& mode = m.modes[k];
    SCOPED_TRACE(mode.name);
    EXPECT_NEAR(mode.design.theta_rad * 180.0 / kPi, shipped_deg[k], 1e-9);
    const ThetaStability t = theta_stability(mode.plant_at(200.0), mode.design, 200.0, o);
    ASSERT_TRUE(t.found);
    bool inside = false;
    for (const ThetaInterval& i : t.stable) inside = inside || i.contains(shipped_deg[k]);
    EXPECT_TRUE(inside);
  }
}

}  // namespace
}  // namespace ambd::control
