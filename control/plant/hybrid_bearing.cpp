#include "control/plant/hybrid_bearing.hpp"

#include <cmath>
#include <complex>

namespace ambd::plant {
namespace {

// Eqs (4)/(5) for both axes at once (they share the denominator X0 (2 X0^2 - x^2 - y^2)^2, so
// one division serves both). Templated so that the Jacobian can differentiate the very same
// expressions by complex step. Written symmetrically: swapping x and y swaps the results
// exactly, to the last bit.
template <typename T>
struct Coefficients {
  T own_current;
  T cross_current;
  T displacement;
};

template <typename T>
struct BothAxes {
  Coefficients<T> x;
  Coefficients<T> y;
};

template <typename T>
Coefficients<T> one_axis(double current_group, double displacement_group, double gap2, T own2,
                         T other2, T xy, T inv_denominator) noexcept {
  const T other_term = gap2 - other2;  // X0^2 - y^2 for the x axis
  const T current_part = current_group * other_term * inv_denominator;
  return {current_part * (2.0 * gap2 + (own2 - other2)), -2.0 * current_part * xy,
          displacement_group * other_term * other_term * inv_denominator};
}

template <typename T>
BothAxes<T> both_axes(double current_group, double displacement_group, double gap_m, T x,
                      T y) noexcept {
  const double gap2 = gap_m * gap_m;
  const T x2 = x * x;
  const T y2 = y * y;
  const T xy = x * y;
  const T d = 2.0 * gap2 - (x2 + y2);
  const T inv_denominator = 1.0 / (gap_m * d * d);
  return {one_axis(current_group, displacement_group, gap2, x2, y2, xy, inv_denominator),
          one_axis(current_group, displacement_group, gap2, y2, x2, xy, inv_denominator)};
}

// Eq (3) plus (6) for one axis.
template <typename T>
T axis_total_force(const Coefficients<T>& c, T own_m, T own_current_A, T other_current_A,
                   T passive_m, double passive_stiffness_N_per_m) noexcept {
  return c.own_current * own_current_A + c.cross_current * other_current_A +
         c.displacement * own_m + passive_stiffness_N_per_m * passive_m;
}

struct Position {
  double x_m;
  double y_m;
};

// The formulas diverge at x^2 + y^2 = 2 X0^2 and lose meaning past the pole faces; keep the
// evaluation point on or inside the circle of radius X0.
Position clamp_to_gap(double x_m, double y_m, double gap_m) noexcept {
  const double r2 = x_m * x_m + y_m * y_m;
  if (!(r2 > gap_m * gap_m)) return {x_m, y_m};
  const double scale = gap_m / std::sqrt(r2);
  return {x_m * scale, y_m * scale};
}

// Eqs (4)/(5) take the position from the magnetic centre.
Position from_magnetic_centre(const HybridBearingParams& p, double x_m, double y_m) noexcept {
  return clamp_to_gap(x_m - p.magnetic_centre_x_m, y_m - p.magnetic_centre_y_m, p.air_gap_m);
}

}  // namespace

CurrentAmplifierConstants current_amplifier_constants(const HybridBearingParams& params) noexcept {
  const double k_mc = 1.0 / params.coil_resistance_ohm;
  const double coil_time_constant_s = params.coil_inductance_H / params.coil_resistance_ohm;
  const double loop = 1.0 + params.amp_kp_V_per_V * k_mc * params.amp_current_feedback_V_per_A;
  return {params.amp_kp_V_per_V * k_mc / loop, coil_time_constant_s / loop};
}

double amplifier_voltage_for_current_ref(const CurrentAmplifierConstants& amplifier,
                                         double current_ref_A) noexcept {
  return current_ref_A / amplifier.gain_A_per_V;
}

double amplifier_current_rate(const CurrentAmplifierConstants& amplifier, double voltage_V,
                              double current_A) noexcept {
  return (amplifier.gain_A_per_V * voltage_V - current_A) / amplifier.time_constant_s;
}

HybridBearing::HybridBearing(const HybridBearingParams& params) noexcept
    : params_(params),
      mmf_A_(params.coercivity_A_per_m * params.magnet_length_m),
      permeance_H_(params.mu0_H_per_m * params.magnet_relative_permeability *
                   params.magnet_area_m2 / params.magnet_length_m),
      current_group_(4.0 * params.turns * mmf_A_ * permeance_H_),
      displacement_group_(mmf_A_ * permeance_H_ * mmf_A_ * permeance_H_ /
                          (params.mu0_H_per_m * params.pole_area_m2)),
      amplifier_(current_amplifier_constants(params)) {}

ForceCoefficients HybridBearing::coefficients(double x_m, double y_m) const noexcept {
  const Position p = from_magnetic_centre(params_, x_m, y_m);
  const double gap_m = params_.air_gap_m;
  const auto c = both_axes(current_group_, displacement_group_, gap_m, p.x_m, p.y_m);
  return {{c.x.own_current, c.x.cross_current, c.x.displacement},
          {c.y.own_current, c.y.cross_current, c.y.displacement}};
}

BearingForce HybridBearing::force(double x_m, double y_m, double current_x_A,
                                  double current_y_A) const noexcept {
  const Position p = from_magnetic_centre(params_, x_m, y_m);
  const auto c = both_axes(current_group_, displacement_group_, params_.air_gap_m, p.x_m, p.y_m);
  const double k_pr = params_.passive_stiffness_N_per_m;
  BearingForce f;
  f.x.own_current_N = c.x.own_current * current_x_A;
  f.x.cross_current_N = c.x.cross_current * current_y_A;
  f.x.displacement_N = c.x.displacement * p.x_m;
  f.x.passive_N = k_pr * x_m;
  f.x.total_N = f.x.own_current_N + f.x.cross_current_N + f.x.displacement_N + f.x.passive_N;
  f.y.own_current_N = c.y.own_current * current_y_A;
  f.y.cross_current_N = c.y.cross_current * current_x_A;
  f.y.displacement_N = c.y.displacement * p.y_m;
  f.y.passive_N = k_pr * y_m;
  f.y.total_N = f.y.own_current_N + f.y.cross_current_N + f.y.displacement_N + f.y.passive_N;
  return f;
}

Eigen::Matrix<double, 2, 4> HybridBearing::force_jacobian(double x_m, double y_m,
                                                          double current_x_A,
                                                          double current_y_A) const noexcept {
  // Complex step: f(v + i h e_k) has imaginary part h df/dv_k + O(h^3) with no subtractive
  // cancellation, so h can be tiny and the result is exact to rounding. (No clamp here: it is
  // not analytic; analysis points lie inside the gap.)
  using C = std::complex<double>;
  const double h_position_m = 1e-20 * params_.air_gap_m;
  const double h_current_A = 1e-20;
  const double gap_m = params_.air_gap_m;
  const double k_pr = params_.passive_stiffness_N_per_m;
  Eigen::Matrix<double, 2, 4> jacobian;
  for (int k = 0; k < 4; ++k) {
    const double h = k < 2 ? h_position_m : h_current_A;
    const C x{x_m, k == 0 ? h : 0.0};
    const C y{y_m, k == 1 ? h : 0.0};
    const C ix{current_x_A, k == 2 ? h : 0.0};
    const C iy{current_y_A, k == 3 ? h : 0.0};
    const C mx = x - params_.magnetic_centre_x_m;
    const C my = y - params_.magnetic_centre_y_m;
    const auto c = both_axes(current_group_, displacement_group_, gap_m, mx, my);
    jacobian(0, k) = axis_total_force(c.x, mx, ix, iy, x, k_pr).imag() / h;
    jacobian(1, k) = axis_total_force(c.y, my, iy, ix, y, k_pr).imag() / h;
  }
  return jacobian;
}

bool HybridBearing::currents_for_force(double x_m, double y_m, double force_x_N, double force_y_N,
                                       double& current_x_A, double& current_y_A) const noexcept {
  // [own_x cross_x; cross_y own_y] [i_x; i_y] = wanted force - current-free force
  const ForceCoefficients c = coefficients(x_m, y_m);
  const BearingForce free = force(x_m, y_m, 0.0, 0.0);
  const double rhs_x = force_x_N - free.x.total_N;
  const double rhs_y = force_y_N - free.y.total_N;
  const double det = c.x.own_current_N_per_A * c.y.own_current_N_per_A -
                     c.x.cross_current_N_per_A * c.y.cross_current_N_per_A;
  const double scale = current_group_ / params_.air_gap_m;  // of the order of k_ix
  if (!(std::abs(det) > 1e-12 * scale * scale)) return false;
  const double ix = (rhs_x * c.y.own_current_N_per_A - c.x.cross_current_N_per_A * rhs_y) / det;
  const double iy = (c.x.own_current_N_per_A * rhs_y - c.y.cross_current_N_per_A * rhs_x) / det;
  if (!std::isfinite(ix) || !std::isfinite(iy)) return false;
  current_x_A = ix;
  current_y_A = iy;
  return true;
}

bool HybridBearing::equilibrium_currents(double x_m, double y_m, double& current_x_A,
                                         double& current_y_A) const noexcept {
  const double weight_N = params_.rotor_mass_kg * params_.gravity_m_s2;
  return currents_for_force(x_m, y_m, 0.0, weight_N, current_x_A, current_y_A);
}

}  // namespace ambd::plant
