#pragma once
// The force part of paper B's alpha-order inverse, eq (13): the coil currents that give the
// rotor a wanted acceleration (phi_x, phi_y) at its present position, from the nominal model's
// nonlinear coefficients (4)-(5), the passive stiffness (6) and gravity. The amplifier part of
// eq (13) (the T_AMP x3' term) is not here: the decoupled controller inverts the amplifier on the
// current this gives (decoupled_lqr_controller.hpp).
#include "control/plant/hybrid_bearing.hpp"

namespace ambd::control {

/// The bearing force at a fixed rotor position is affine in the coil currents (eq 3):
/// f = B i + f_free, with B = [[k_ix, k_iy], [k_yx, k_iy']] and f_free the current-free part
/// (k_x, k_pr terms). Gravity is not in it.
struct BearingForceMap {
  double b_xx_N_per_A = 0.0;  ///< k_ix
  double b_xy_N_per_A = 0.0;  ///< k_iy (i_y's share of f_x)
  double b_yx_N_per_A = 0.0;  ///< k_yx (i_x's share of f_y)
  double b_yy_N_per_A = 0.0;  ///< k_iy'
  double free_x_N = 0.0;
  double free_y_N = 0.0;

  [[nodiscard]] double determinant() const noexcept {
    return b_xx_N_per_A * b_yy_N_per_A - b_xy_N_per_A * b_yx_N_per_A;
  }
};

/// The currents of one inverse evaluation.
struct InverseCurrents {
  double x_A = 0.0;
  double y_A = 0.0;
  /// det(B) / det(B at the magnetic centre); 1 at the centre, about 1.29 anywhere within half
  /// the air gap, 0 where one axis loses its current stiffness (a pole face).
  double determinant_ratio = 1.0;
  /// The determinant was below the guard (or not finite) and was held at the guard value.
  bool guarded = false;
};

/// Eq (13) without the amplifier, on nominal parameters, real-time safe after construction.
///
///   i = B(x, y)^-1 (m (phi + g e_y) - f_free(x, y))
///
/// i.e. Cramer's rule on eq (3), which is eq (13)'s numerator over its determinant
/// k_ix k_iy' - k_yx k_iy. Guard: where det(B) / det0 < min_determinant_ratio (det0 at the
/// magnetic centre; large excursions towards a pole face, or a corrupt position), the division
/// uses min_determinant_ratio det0 instead: the currents stay bounded and the result says it
/// was guarded. Nothing is ever divided by a determinant near zero.
class HybridBearingInverse {
 public:
  /// min_determinant_ratio in (0, 1]; throws std::invalid_argument otherwise.
  HybridBearingInverse(const plant::HybridBearingParams& nominal, double min_determinant_ratio);

  /// Real-time safe. B and f_free at (x_m, y_m) from the nominal model (positions beyond the
  /// air gap are evaluated on it, as HybridBearing does).
  [[nodiscard]] BearingForceMap force_map(double x_m, double y_m) const noexcept;

  /// Real-time safe. The currents for accelerations (phi_x, phi_y) [m/s^2] with the map of the
  /// rotor's position.
  [[nodiscard]] InverseCurrents currents(const BearingForceMap& map, double phi_x_m_s2,
                                         double phi_y_m_s2) const noexcept;

  /// Real-time safe. The forward model: the rotor's acceleration [m/s^2] (x, y) under currents
  /// (i_x, i_y) with a position's map, gravity included.
  void acceleration(const BearingForceMap& map, double current_x_A, double current_y_A,
                    double& acc_x_m_s2, double& acc_y_m_s2) const noexcept;

  [[nodiscard]] const plant::HybridBearing& bearing() const noexcept { return bearing_; }
  [[nodiscard]] double mass_kg() const noexcept { return mass_kg_; }
  [[nodiscard]] double centre_determinant() const noexcept { return centre_determinant_; }
  [[nodiscard]] double min_determinant_ratio() const noexcept { return min_ratio_; }

 private:
  plant::HybridBearing bearing_;
  double mass_kg_;
  double inv_mass_per_kg_;
  double gravity_m_s2_;
  double centre_determinant_;
  double min_ratio_;
};

}  // namespace ambd::control
