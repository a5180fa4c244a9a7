#include "control/controllers/hybrid_bearing_inverse.hpp"

#include <cmath>
#include <stdexcept>

namespace ambd::control {
namespace {

double centre_determinant_of(const plant::HybridBearing& bearing) {
  const plant::HybridBearingParams& p = bearing.params();
  const plant::ForceCoefficients c =
      bearing.coefficients(p.magnetic_centre_x_m, p.magnetic_centre_y_m);
  return c.x.own_current_N_per_A * c.y.own_current_N_per_A -
         c.x.cross_current_N_per_A * c.y.cross_current_N_per_A;
}

}  // namespace

HybridBearingInverse::HybridBearingInverse(const plant::HybridBearingParams& nominal,
                                           double min_determinant_ratio)
    : bearing_(nominal),
      mass_kg_(nominal.rotor_mass_kg),
      inv_mass_per_kg_(1.0 / nominal.rotor_mass_kg),
      gravity_m_s2_(nominal.gravity_m_s2),
      centre_determinant_(centre_determinant_of(bearing_)),
      min_ratio_(min_determinant_ratio) {
  if (!(min_determinant_ratio > 0.0 && min_determinant_ratio <= 1.0)) {
    throw std::invalid_argument("min_determinant_ratio must be in (0, 1]");
  }
  if (!(nominal.rotor_mass_kg > 0.0) || !std::isfinite(nominal.rotor_mass_kg) ||
      !(centre_determinant_ > 0.0) || !std::isfinite(centre_determinant_)) {
    throw std::invalid_argument(
        "the nominal bearing must have a positive mass and current stiffness");
  }
}

BearingForceMap HybridBearingInverse::force_map(double x_m, double y_m) const noexcept {
  const plant::ForceCoefficients c = bearing_.coefficients(x_m, y_m);
  const plant::BearingForce free = bearing_.force(x_m, y_m, 0.0, 0.0);
  return {c.x.own_current_N_per_A,
          c.x.cross_current_N_per_A,
          c.y.cross_current_N_per_A,
          c.y.own_current_N_per_A,
          free.x.total_N,
          free.y.total_N};
}

InverseCurrents HybridBearingInverse::currents(const BearingForceMap& map, double phi_x_m_s2,
                                               double phi_y_m_s2) const noexcept {
  InverseCurrents out;
  const double det = map.determinant();
  out.determinant_ratio = det / centre_determinant_;
  double used = det;
  if (!(out.determinant_ratio >= min_ratio_)) {  // also NaN
    used = min_ratio_ * centre_determinant_;
    out.guarded = true;
  }
  // The force the currents must add to the current-free part: m (phi + g e_y) - f_free.
  const double fx = mass_kg_ * phi_x_m_s2 - map.free_x_N;
  const double fy = mass_kg_ * (phi_y_m_s2 + gravity_m_s2_) - map.free_y_N;
  const double inv = 1.0 / used;
  out.x_A = (map.b_yy_N_per_A * fx - map.b_xy_N_per_A * fy) * inv;
  out.y_A = (map.b_xx_N_per_A * fy - map.b_yx_N_per_A * fx) * inv;
  return out;
}

void HybridBearingInverse::acceleration(const BearingForceMap& map, double current_x_A,
                                        double current_y_A, double& acc_x_m_s2,
                                        double& acc_y_m_s2) const noexcept {
  acc_x_m_s2 = (map.b_xx_N_per_A * current_x_A + map.b_xy_N_per_A * current_y_A + map.free_x_N) *
               inv_mass_per_kg_;
  acc_y_m_s2 = (map.b_yx_N_per_A * current_x_A + map.b_yy_N_per_A * current_y_A + map.free_y_N) *
                   inv_mass_per_kg_ -
               gravity_m_s2_;
}

}  // namespace ambd::control
