#include "control/plant/hybrid_bearing.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace ambd::plant {
namespace {

// Reference values: /work/shared/reference/model-check/amb001_model.txt (Python, same eqs).
constexpr double kUm = 1e-6;

TEST(HybridBearing, MagnetConstantsFromTable1) {
  const HybridBearing b{HybridBearingParams{}};
  EXPECT_NEAR(b.magnet_mmf_A(), 4776.0, 1e-9);
  EXPECT_NEAR(b.magnet_permeance_H(), 2.014e-7, 0.001e-7);
}

TEST(HybridBearing, CoefficientsAtOriginMatchClosedForms) {
  const HybridBearingParams p;
  const HybridBearing b{p};
  const double f = b.magnet_mmf_A();
  const double g = b.magnet_permeance_H();
  const ForceCoefficients c = b.coefficients(0.0, 0.0);
  // At x = y = 0, eq (4) reduces to k_ix = 2 N F G / X0 and k_x = (F G)^2 / (4 mu0 A X0).
  const double k_i = 2.0 * p.turns * f * g / p.air_gap_m;
  const double k_x = f * g * f * g / (4.0 * p.mu0_H_per_m * p.pole_area_m2 * p.air_gap_m);
  EXPECT_NEAR(c.x.own_current_N_per_A, k_i, 1e-9 * k_i);
  EXPECT_NEAR(c.x.displacement_N_per_m, k_x, 1e-9 * k_x);
  EXPECT_NEAR(c.x.own_current_N_per_A, 1154.5, 0.1);
  EXPECT_NEAR(c.x.displacement_N_per_m, 2.565e6, 0.001e6);
  EXPECT_EQ(c.x.cross_current_N_per_A, 0.0);
  EXPECT_EQ(c.y.cross_current_N_per_A, 0.0);
  EXPECT_DOUBLE_EQ(c.y.own_current_N_per_A, c.x.own_current_N_per_A);
  EXPECT_DOUBLE_EQ(c.y.displacement_N_per_m, c.x.displacement_N_per_m);
}

TEST(HybridBearing, CoefficientsOffCentreMatchModelCheck) {
  const HybridBearing b{HybridBearingParams{}};
  const ForceCoefficients c = b.coefficients(20 * kUm, 20 * kUm);
  EXPECT_NEAR(c.x.cross_current_N_per_A, -11.66, 0.01);
  EXPECT_NEAR(c.y.cross_current_N_per_A, -11.66, 0.01);
  EXPECT_NEAR(c.x.own_current_N_per_A, 1166.1, 0.1);
  EXPECT_NEAR(c.x.displacement_N_per_m, 2.565e6, 0.001e6);

  const ForceCoefficients d = b.coefficients(40 * kUm, 20 * kUm);
  EXPECT_NEAR(d.x.own_current_N_per_A, 1220.3, 0.1);
  EXPECT_NEAR(d.x.cross_current_N_per_A, -24.05, 0.01);
  EXPECT_NEAR(d.x.displacement_N_per_m, 2.644e6, 0.001e6);
  EXPECT_NEAR(d.y.own_current_N_per_A, 1148.4, 0.1);
  EXPECT_NEAR(d.y.cross_current_N_per_A, -23.32, 0.01);
  EXPECT_NEAR(d.y.displacement_N_per_m, 2.486e6, 0.001e6);
}

TEST(HybridBearing, AmplifierConstantsOfEq7) {
  const HybridBearingParams p;
  const CurrentAmplifierConstants a = current_amplifier_constants(p);
  EXPECT_NEAR(a.gain_A_per_V, 0.0700, 0.00005);
  EXPECT_NEAR(a.time_constant_s, 0.625e-3, 0.001e-3);
  // Closed form of the loop: K_G = KP/(R + KP i_co), T_AMP = L/(R + KP i_co).
  const double r_loop = p.coil_resistance_ohm + p.amp_kp_V_per_V * p.amp_current_feedback_V_per_A;
  EXPECT_NEAR(a.gain_A_per_V, p.amp_kp_V_per_V / r_loop, 1e-15);
  EXPECT_NEAR(a.time_constant_s, p.coil_inductance_H / r_loop, 1e-15);
}

TEST(HybridBearing, CurrentReferenceHasUnitDcGain) {
  const CurrentAmplifierConstants a = current_amplifier_constants(HybridBearingParams{});
  const double i_ref = 0.37;
  const double u = amplifier_voltage_for_current_ref(a, i_ref);
  EXPECT_NEAR(amplifier_current_rate(a, u, i_ref), 0.0, 1e-12);  // i = i_ref is the rest point
  // Away from it the current relaxes towards i_ref at 1/T_AMP.
  EXPECT_NEAR(amplifier_current_rate(a, u, 0.0), i_ref / a.time_constant_s, 1e-9);
}

TEST(HybridBearing, SwappingXAndYSwapsTheAxes) {
  HybridBearingParams p;
  p.passive_stiffness_N_per_m = 0.3e6;
  const HybridBearing b{p};
  for (double u : {-70.0, -13.0, 0.0, 5.0, 41.0}) {
    for (double v : {-55.0, 0.0, 8.0, 66.0}) {
      const double a = u * kUm;
      const double c = v * kUm;
      const ForceCoefficients k1 = b.coefficients(a, c);
      const ForceCoefficients k2 = b.coefficients(c, a);
      EXPECT_DOUBLE_EQ(k1.x.own_current_N_per_A, k2.y.own_current_N_per_A);
      EXPECT_DOUBLE_EQ(k1.x.cross_current_N_per_A, k2.y.cross_current_N_per_A);
      EXPECT_DOUBLE_EQ(k1.x.displacement_N_per_m, k2.y.displacement_N_per_m);
      const BearingForce f1 = b.force(a, c, 0.3, -0.2);
      const BearingForce f2 = b.force(c, a, -0.2, 0.3);
      EXPECT_DOUBLE_EQ(f1.x.total_N, f2.y.total_N);
      EXPECT_DOUBLE_EQ(f1.y.total_N, f2.x.total_N);
      EXPECT_DOUBLE_EQ(f1.x.cross_current_N, f2.y.cross_current_N);
    }
  }
}

TEST(HybridBearing, CentredUnbiasedAxisFeelsNoCoupling) {
  // Every coupling term is a product of x and y: with the rotor centred in y and no y current,
  // nothing the x axis does (any displacement, any current) produces a y force.
  const HybridBearing b{HybridBearingParams{}};
  for (double x : {-90.0, -20.0, 0.0, 20.0, 90.0}) {
    for (double ix : {-1.0, 0.0, 0.25, 2.0}) {
      const BearingForce f = b.force(x * kUm, 0.0, ix, 0.0);
      EXPECT_EQ(f.y.total_N, 0.0);
      EXPECT_EQ(f.y.cross_current_N, 0.0);
      EXPECT_EQ(f.x.cross_current_N, 0.0);
      EXPECT_EQ(b.coefficients(x * kUm, 0.0).x.cross_current_N_per_A, 0.0);
      EXPECT_EQ(b.coefficients(0.0, x * kUm).y.cross_current_N_per_A, 0.0);
    }
  }
  // The same x motion with the rotor off-centre in y does reach y.
  const BearingForce off = b.force(20 * kUm, 20 * kUm, 0.25, 0.0);
  EXPECT_LT(off.y.cross_current_N, -1.0);  // k_yx (-11.7 N/A) times 0.25 A
}

TEST(HybridBearing, ForcePartsAddUpAboutTheirCentres) {
  HybridBearingParams p;
  p.passive_stiffness_N_per_m = 0.3e6;
  p.magnetic_centre_x_m = 5 * kUm;
  p.magnetic_centre_y_m = -8 * kUm;
  const HybridBearing b{p};
  const double x = 30 * kUm, y = -12 * kUm;
  const BearingForce f = b.force(x, y, 0.4, -0.1);
  // Eqs (4)/(5) see the position from the magnetic centre; the passive ring the geometric one.
  HybridBearingParams centred = p;
  centred.magnetic_centre_x_m = 0.0;
  centred.magnetic_centre_y_m = 0.0;
  const ForceCoefficients c = HybridBearing{centred}.coefficients(x - 5 * kUm, y + 8 * kUm);
  EXPECT_DOUBLE_EQ(f.x.own_current_N, c.x.own_current_N_per_A * 0.4);
  EXPECT_DOUBLE_EQ(f.x.cross_current_N, c.x.cross_current_N_per_A * -0.1);
  EXPECT_DOUBLE_EQ(f.x.displacement_N, c.x.displacement_N_per_m * (x - 5 * kUm));
  EXPECT_DOUBLE_EQ(f.y.displacement_N, c.y.displacement_N_per_m * (y + 8 * kUm));
  EXPECT_DOUBLE_EQ(f.x.passive_N, 0.3e6 * x);
  EXPECT_DOUBLE_EQ(f.y.passive_N, 0.3e6 * y);
  EXPECT_DOUBLE_EQ(f.x.total_N,
                   f.x.own_current_N + f.x.cross_current_N + f.x.displacement_N + f.x.passive_N);
  EXPECT_DOUBLE_EQ(f.y.total_N,
                   f.y.own_current_N + f.y.cross_current_N + f.y.displacement_N + f.y.passive_N);
}

TEST(HybridBearing, MagneticCentreIsTheForceFreePoint) {
  HybridBearingParams p;
  p.magnetic_centre_x_m = 12 * kUm;
  p.magnetic_centre_y_m = -20 * kUm;
  const HybridBearing b{p};
  const BearingForce at_centre = b.force(12 * kUm, -20 * kUm, 0.0, 0.0);
  EXPECT_EQ(at_centre.x.total_N, 0.0);
  EXPECT_EQ(at_centre.y.total_N, 0.0);
  // At the sensor zero the bias pulls the rotor away from the magnetic centre: -k_x c.
  const BearingForce at_zero = b.force(0.0, 0.0, 0.0, 0.0);
  EXPECT_NEAR(at_zero.x.total_N, -2.565e6 * 12 * kUm, 0.01 * 2.565e6 * 12 * kUm);
  EXPECT_NEAR(at_zero.y.total_N, 2.565e6 * 20 * kUm, 0.01 * 2.565e6 * 20 * kUm);
  // Holding the rotor at the sensor zero then needs currents in both axes, even without
  // gravity: a bias that couples the axes.
  p.gravity_m_s2 = 0.0;
  double ix = 0.0, iy = 0.0;
  ASSERT_TRUE(HybridBearing{p}.equilibrium_currents(0.0, 0.0, ix, iy));
  // About k_x c / k_ix (the model-check's i_y0 = -0.044 A for a 20 um y offset).
  EXPECT_NEAR(ix, 2.565e6 * 12 * kUm / 1154.5, 0.03 * 0.0267);
  EXPECT_NEAR(iy, -2.565e6 * 20 * kUm / 1154.5, 0.03 * 0.0444);
}

TEST(HybridBearing, JacobianAtOriginIsTheLinearBearing) {
  HybridBearingParams p;
  p.passive_stiffness_N_per_m = 0.3e6;
  const HybridBearing b{p};
  const ForceCoefficients c = b.coefficients(0.0, 0.0);
  const Eigen::Matrix<double, 2, 4> j = b.force_jacobian(0.0, 0.0, 0.0, 0.0);
  const double k_x = c.x.displacement_N_per_m + p.passive_stiffness_N_per_m;
  EXPECT_NEAR(j(0, 0), k_x, 1e-9 * k_x);
  EXPECT_NEAR(j(1, 1), k_x, 1e-9 * k_x);
  EXPECT_NEAR(j(0, 2), c.x.own_current_N_per_A, 1e-9 * c.x.own_current_N_per_A);
  EXPECT_NEAR(j(1, 3), c.y.own_current_N_per_A, 1e-9 * c.y.own_current_N_per_A);
  EXPECT_EQ(j(0, 1), 0.0);
  EXPECT_EQ(j(1, 0), 0.0);
  EXPECT_EQ(j(0, 3), 0.0);
  EXPECT_EQ(j(1, 2), 0.0);
}

TEST(HybridBearing, JacobianOffCentreMatchesFiniteDifferences) {
  HybridBearingParams p;
  p.passive_stiffness_N_per_m = 0.3e6;
  const HybridBearing b{p};
  const double v[4] = {35 * kUm, -25 * kUm, 0.3, 0.17};
  const Eigen::Matrix<double, 2, 4> j = b.force_jacobian(v[0], v[1], v[2], v[3]);
  const double h[4] = {1e-9, 1e-9, 1e-6, 1e-6};
  for (int k = 0; k < 4; ++k) {
    double plus[4] = {v[0], v[1], v[2], v[3]};
    double minus[4] = {v[0], v[1], v[2], v[3]};
    plus[k] += h[k];
    minus[k] -= h[k];
    const BearingForce fp = b.force(plus[0], plus[1], plus[2], plus[3]);
    const BearingForce fm = b.force(minus[0], minus[1], minus[2], minus[3]);
    const double dfx = (fp.x.total_N - fm.x.total_N) / (2 * h[k]);
    const double dfy = (fp.y.total_N - fm.y.total_N) / (2 * h[k]);
    const double tol_x = 1e-6 * std::abs(j(0, k)) + (k < 2 ? 1e-1 : 1e-6);
    const double tol_y = 1e-6 * std::abs(j(1, k)) + (k < 2 ? 1e-1 : 1e-6);
    EXPECT_NEAR(j(0, k), dfx, tol_x) << "column " << k;
    EXPECT_NEAR(j(1, k), dfy, tol_y) << "column " << k;
  }
  // Off-centre, y motion does change the x force: the coupling the decoupler must cancel.
  EXPECT_GT(std::abs(j(0, 1)), 1e3);
  EXPECT_GT(std::abs(j(0, 3)), 1.0);
}

TEST(HybridBearing, CurrentsForForceHoldTheRotor) {
  const HybridBearing b{HybridBearingParams{}};
  const double x = 15 * kUm, y = -30 * kUm;
  const double weight_N = 20.0 * 9.81;
  double ix = 0.0, iy = 0.0;
  ASSERT_TRUE(b.currents_for_force(x, y, 0.0, weight_N, ix, iy));
  const BearingForce f = b.force(x, y, ix, iy);
  EXPECT_NEAR(f.x.total_N, 0.0, 1e-9);
  EXPECT_NEAR(f.y.total_N, weight_N, 1e-9);
  // At the centre only the weight is to carry: i_y = m g / k_iy(0,0), i_x = 0.
  ASSERT_TRUE(b.equilibrium_currents(0.0, 0.0, ix, iy));
  EXPECT_NEAR(iy, weight_N / b.coefficients(0.0, 0.0).y.own_current_N_per_A, 1e-12);
  EXPECT_NEAR(ix, 0.0, 1e-15);
  EXPECT_NEAR(iy, 0.170, 0.001);  // model-check: i_y0 = 0.170 A for 20 kg
}

TEST(HybridBearing, OnThePoleFaceTheYCoilHasNoGrip) {
  // At x = X0, y = 0 the y current stiffness (X0^2 - x^2) vanishes: no current can hold y.
  const HybridBearingParams p;
  const HybridBearing b{p};
  double ix = 7.0, iy = 7.0;
  EXPECT_FALSE(b.currents_for_force(p.air_gap_m, 0.0, 0.0, 1.0, ix, iy));
  EXPECT_EQ(ix, 7.0);
  EXPECT_EQ(iy, 7.0);
}

TEST(HybridBearing, PositionsBeyondTheGapAreEvaluatedOnIt) {
  const HybridBearingParams p;
  const HybridBearing b{p};
  const double x0 = p.air_gap_m;
  // 2 X0^2 - x^2 - y^2 would vanish here; the clamp keeps every coefficient finite.
  const ForceCoefficients far = b.coefficients(x0, x0);
  const ForceCoefficients edge = b.coefficients(x0 / std::sqrt(2.0), x0 / std::sqrt(2.0));
  EXPECT_TRUE(std::isfinite(far.x.displacement_N_per_m));
  EXPECT_DOUBLE_EQ(far.x.displacement_N_per_m, edge.x.displacement_N_per_m);
  EXPECT_DOUBLE_EQ(far.y.cross_current_N_per_A, edge.y.cross_current_N_per_A);
  const BearingForce f = b.force(3 * x0, 0.0, 1.0, 0.0);
  EXPECT_TRUE(std::isfinite(f.x.total_N));
  EXPECT_DOUBLE_EQ(f.x.displacement_N, b.coefficients(x0, 0.0).x.displacement_N_per_m * x0);
}

}  // namespace
}  // namespace ambd::plant
