// Model A with an axis's coils switched off (plant::CoilSwitch): a coil-biased bearing then has
// neither bias nor control current on that axis, so the rotor moves there as a free body: it
// falls under gravity on y and keeps its speed on x, against the exponential run-off that the
// negative stiffness k_x gives with the coils on.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "control/plant/point_mass_plant.hpp"
#include "control/plant/rigid_rotor_plant.hpp"

namespace ambd::plant {
namespace {

double signal(const PointMassPlant& p, const std::string& name) {
  std::vector<double> out(p.signal_names().size());
  p.signals(out);
  const auto names = p.signal_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return out[i];
  }
  ADD_FAILURE() << "no signal " << name;
  return 0.0;
}

PointMassParams quiet_params() {
  PointMassParams params;
  params.noise = {};
  params.runout = {};
  return params;
}

TEST(PlantCoilSwitch, AnAxisWithItsCoilsOffIsAFreeBody) {
  const PointMassParams params = quiet_params();
  PointMassPlant p(params, 1);
  const double x0_m = 10e-6, vx_m_s = 1e-3;
  p.place_rotor(x0_m, 0.0, vx_m_s, 0.0);
  p.set_coils_energised({false, false, true, true});
  const double dt_s = 1e-4;
  const int steps = 50;  // 5 ms: 12 um of fall, clear of the 250 um ring
  for (int k = 0; k < steps; ++k) p.step(dt_s, {1.0, 1.0, 0.0, 0.0});  // refs ignored
  const double t_s = dt_s * steps;
  // RK4 is exact on these polynomials.
  EXPECT_NEAR(p.state()(0), x0_m + vx_m_s * t_s, 1e-12);
  EXPECT_NEAR(p.state()(1), -0.5 * params.gravity_m_s2 * t_s * t_s, 1e-12);
  EXPECT_NEAR(p.state()(3), -params.gravity_m_s2 * t_s, 1e-10);
  EXPECT_EQ(p.state()(4), 0.0);
  EXPECT_EQ(p.state()(5), 0.0);
  EXPECT_EQ(signal(p, "f_x"), 0.0);
  EXPECT_EQ(signal(p, "f_y"), 0.0);
}

TEST(PlantCoilSwitch, OneAxisOffLeavesTheOtherItsNegativeStiffness) {
  const PointMassParams params = quiet_params();
  PointMassPlant off(params, 1);
  off.place_rotor(10e-6, 0.0);
  off.set_coils_energised({true, false, true, true});  // y off: falls; x keeps k_x
  const double dt_s = 1e-4;
  const int steps = 20;
  for (int k = 0; k < steps; ++k) off.step(dt_s, {});
  // x from rest at x0 under x'' = (k_x / m) x: x0 cosh(w t).
  const double w = std::sqrt(params.k_x_N_m / params.mass_kg);
  EXPECT_NEAR(off.state()(0), 10e-6 * std::cosh(w * dt_s * steps), 1e-10);
  const double t_s = dt_s * steps;
  EXPECT_NEAR(off.state()(1), -0.5 * params.gravity_m_s2 * t_s * t_s, 1e-12);
}

TEST(PlantCoilSwitch, SwitchingBackOnRestoresTheBearing) {
  const PointMassParams params = quiet_params();
  PointMassPlant p(params, 1);
  p.place_rotor(10e-6, 0.0);
  p.set_coils_energised({false, false, true, true});
  p.set_coils_energised({true, true, true, true});
  p.step(1e-4, {});
  EXPECT_NEAR(signal(p, "f_x"), params.k_x_N_m * p.state()(0), 1e-6);
}

TEST(PlantCoilSwitch, ModelCAxesWithTheirCoilsOffAreFree) {
  // All coils off: the level rotor at the centre falls as a free body, both planes alike.
  RigidRotorParams params;
  params.noise = {};
  params.runout = {};
  RigidRotorPlant p(params, 1);
  p.place_rotor(Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero());
  p.set_coils_energised({false, false, false, false});
  const double dt_s = 1e-4;
  const int steps = 50;
  for (int k = 0; k < steps; ++k) p.step(dt_s, {1.0, 1.0, 1.0, 1.0});
  const double t_s = dt_s * steps;
  EXPECT_NEAR(p.state()(1), -0.5 * params.gravity_m_s2 * t_s * t_s, 1e-12);  // y
  EXPECT_NEAR(p.state()(3), 0.0, 1e-15);                                     // level
  EXPECT_NEAR(p.state()(0), 0.0, 1e-15);
  std::vector<double> out(p.signal_names().size());
  p.signals(out);
  for (std::size_t a = 0; a < 4; ++a) EXPECT_EQ(out[8 + a], 0.0);  // f_<a>

  // Bearing A's y off, B's on: B's negative stiffness pulls its end down faster, so end A
  // (z = +l) stays higher: slope b > 0.
  RigidRotorPlant q(params, 1);
  q.place_rotor(Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero());
  q.set_coils_energised({true, false, true, true});
  for (int k = 0; k < steps; ++k) q.step(dt_s, {});
  EXPECT_GT(q.state()(3), 0.0);
}

}  // namespace
}  // namespace ambd::plant
