// The force part of paper B's inverse (eq 13) against the bearing's own forward force (eqs 3-6)
// and against eq (13) as the paper writes it; and its determinant guard.
#include "control/controllers/hybrid_bearing_inverse.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

constexpr double kUm = 1e-6;

plant::HybridBearingParams with_passive_and_offset() {
  plant::HybridBearingParams p;
  p.passive_stiffness_N_per_m = 0.3e6;
  p.magnetic_centre_x_m = 8 * kUm;
  p.magnetic_centre_y_m = -12 * kUm;
  return p;
}

// At the centre with no acceleration wanted the currents carry the weight: i_y = m g / k_iy,
// 20 kg * 9.81 / 1154.5 N/A = 0.170 A (config/controllers/pid_paper_b.json's bias).
TEST(HybridBearingInverse, HoldsTheWeightAtTheCentre) {
  const HybridBearingInverse inv(plant::HybridBearingParams{}, 0.5);
  const InverseCurrents i = inv.currents(inv.force_map(0.0, 0.0), 0.0, 0.0);
  EXPECT_NEAR(i.x_A, 0.0, 1e-15);
  EXPECT_NEAR(i.y_A, 20.0 * 9.81 / 1154.5, 1e-4);
  EXPECT_NEAR(i.determinant_ratio, 1.0, 1e-12);
  EXPECT_FALSE(i.guarded);
}

// The currents the inverse returns, put into the bearing's forward force (HybridBearing, a
// separate code path), give exactly the wanted accelerations, also where x y != 0 couples the
// axes and with a passive bearing and a magnetic-centre offset.
TEST(HybridBearingInverse, ForwardForceOfTheInverseIsTheWantedAcceleration) {
  const plant::HybridBearingParams p = with_passive_and_offset();
  const HybridBearingInverse inv(p, 0.5);
  const plant::HybridBearing bearing(p);
  for (double x : {-60 * kUm, 0.0, 25 * kUm, 70 * kUm}) {
    for (double y : {-45 * kUm, 0.0, 30 * kUm}) {
      for (const auto& [ax, ay] :
           {std::pair{0.0, 0.0}, std::pair{35.8, -12.0}, std::pair{-3.0, 50.0}}) {
        const InverseCurrents i = inv.currents(inv.force_map(x, y), ax, ay);
        ASSERT_FALSE(i.guarded);
        const plant::BearingForce f = bearing.force(x, y, i.x_A, i.y_A);
        EXPECT_NEAR(f.x.total_N / p.rotor_mass_kg, ax, 1e-9) << x << " " << y;
        EXPECT_NEAR(f.y.total_N / p.rotor_mass_kg - p.gravity_m_s2, ay, 1e-9) << x << " " << y;
        double back_x = 0.0;
        double back_y = 0.0;
        inv.acceleration(inv.force_map(x, y), i.x_A, i.y_A, back_x, back_y);
        EXPECT_NEAR(back_x, ax, 1e-9);
        EXPECT_NEAR(back_y, ay, 1e-9);
      }
    }
  }
}

// Eq (13) as printed (no gravity, magnetic centre at the sensor zero), with the force part only:
//   i_x = [m (k_yy phi1 - k_xy phi2) - k_yy (k_x + k_pr) x + k_xy (k_y + k_pr) y] / det
//   i_y = [m (k_xx phi2 - k_yx phi1) - k_xx (k_y + k_pr) y + k_yx (k_x + k_pr) x] / det
// with k_xx = k_{xi,x} (i_x in f_x), k_xy = k_{xi,y} (i_y in f_x), k_yx, k_yy likewise and
// det = k_xx k_yy - k_yx k_xy.
TEST(HybridBearingInverse, IsEq13OfThePaper) {
  plant::HybridBearingParams p;
  p.gravity_m_s2 = 0.0;
  p.passive_stiffness_N_per_m = -0.2e6;
  const HybridBearingInverse inv(p, 0.5);
  const plant::HybridBearing bearing(p);
  const double m = p.rotor_mass_kg;
  const double kpr = p.passive_stiffness_N_per_m;
  for (const auto& [x, y] : {std::pair{40 * kUm, 20 * kUm}, std::pair{-30 * kUm, 55 * kUm}}) {
    const plant::ForceCoefficients c = bearing.coefficients(x, y);
    const double kxx = c.x.own_current_N_per_A;
    const double kxy = c.x.cross_current_N_per_A;
    const double kyx = c.y.cross_current_N_per_A;
    const double kyy = c.y.own_current_N_per_A;
    const double kx = c.x.displacement_N_per_m;
    const double ky = c.y.displacement_N_per_m;
    const double det = kxx * kyy - kyx * kxy;
    const double phi1 = 12.0;
    const double phi2 = -7.0;
    const double ix =
        (m * (kyy * phi1 - kxy * phi2) - kyy * (kx + kpr) * x + kxy * (ky + kpr) * y) / det;
    const double iy =
        (m * (kxx * phi2 - kyx * phi1) - kxx * (ky + kpr) * y + kyx * (kx + kpr) * x) / det;
    const InverseCurrents i = inv.currents(inv.force_map(x, y), phi1, phi2);
    EXPECT_NEAR(i.x_A, ix, 1e-12 * std::abs(ix) + 1e-15);
    EXPECT_NEAR(i.y_A, iy, 1e-12 * std::abs(iy) + 1e-15);
    EXPECT_NE(kxy, 0.0);  // the cross terms are really exercised
  }
}

// Within half the air gap (inside the touchdown clearance) the determinant never drops below
// its value at the centre, so the guard does not act in normal operation.
TEST(HybridBearingInverse, DeterminantStaysAboveTheCentreValueWithinHalfTheGap) {
  const plant::HybridBearingParams p;
  const HybridBearingInverse inv(p, 0.5);
  const double r_max = 0.5 * p.air_gap_m;
  double lowest = 1e9;
  for (int ir = 0; ir <= 10; ++ir) {
    for (int ia = 0; ia < 36; ++ia) {
      const double r = r_max * ir / 10.0;
      const double a = ia * 10.0 * 3.14159265358979 / 180.0;
      lowest = std::fmin(lowest, inv.force_map(r * std::cos(a), r * std::sin(a)).determinant() /
                                     inv.centre_determinant());
    }
  }
  EXPECT_GE(lowest, 1.0 - 1e-12);
}

// Towards a pole face, k_iy' -> 0 along x and det -> 0: the guard holds the divisor at
// min_ratio det0, so the currents stay finite and bounded, and says so.
TEST(HybridBearingInverse, GuardHoldsTheDeterminantNearAPoleFace) {
  const plant::HybridBearingParams p;
  const HybridBearingInverse inv(p, 0.5);
  const double near_pole = 0.999 * p.air_gap_m;
  const BearingForceMap map = inv.force_map(near_pole, 0.0);
  EXPECT_LT(map.determinant() / inv.centre_determinant(), 0.5);
  const InverseCurrents i = inv.currents(map, 0.0, 0.0);
  EXPECT_TRUE(i.guarded);
  EXPECT_LT(i.determinant_ratio, 0.5);
  ASSERT_TRUE(std::isfinite(i.x_A) && std::isfinite(i.y_A));
  // |i| <= |adj(B)| |f| / (0.5 det0): with |f| the weight and the current-free force.
  const double bound =
      (std::abs(map.b_xx_N_per_A) + std::abs(map.b_yy_N_per_A) + std::abs(map.b_xy_N_per_A) +
       std::abs(map.b_yx_N_per_A)) *
      (p.rotor_mass_kg * p.gravity_m_s2 + std::abs(map.free_x_N) + std::abs(map.free_y_N)) /
      (0.5 * inv.centre_determinant());
  EXPECT_LT(std::abs(i.x_A) + std::abs(i.y_A), bound);
  // On the pole face itself (and beyond: evaluated on it) det is exactly 0: still guarded.
  const InverseCurrents on = inv.currents(inv.force_map(1.5 * p.air_gap_m, 0.0), 1.0, 1.0);
  EXPECT_TRUE(on.guarded);
  EXPECT_TRUE(std::isfinite(on.x_A) && std::isfinite(on.y_A));
}

TEST(HybridBearingInverse, RejectsABadGuard) {
  EXPECT_THROW(HybridBearingInverse(plant::HybridBearingParams{}, 0.0), std::invalid_argument);
  EXPECT_THROW(HybridBearingInverse(plant::HybridBearingParams{}, 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace ambd::control
