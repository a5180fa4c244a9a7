#pragma once
// The physics of paper B (Cui, Pan, Li 2014, OPE 22(10):2747): a 2-DOF radial hybrid magnetic
// bearing whose bias flux comes from a permanent magnet, with the nonlinear current and
// displacement stiffnesses of eqs (4)/(5) that couple x and y, a passive permanent-magnet
// bearing (6) and a current-loop amplifier (7). Pure functions of the rotor position and the
// coil currents; the rotor's motion, sensors and touchdown bearing live in model B (model_b.hpp).
//
// Conventions. Positions x, y are the rotor's displacement from the geometric bearing centre,
// which is the sensor zero. The permanent-magnet force vanishes at the magnetic centre, which
// magnetic asymmetry puts at (magnetic_centre_x_m, magnetic_centre_y_m); eqs (4)/(5) are
// evaluated at the position relative to it. The passive bearing (6) acts about the geometric
// centre. Forces are on the rotor, positive along +x/+y. k_x > 0 is a negative (destabilising)
// stiffness: f = ... + k_x x pushes the rotor away from the centre, as in eq (3). A positive
// coil current pushes the rotor towards +x/+y.
#include <Eigen/Core>

namespace ambd::plant {

/// Parameters of paper B's rotor and bearing (Table 1 and text) plus what the paper leaves
/// out. config/plants/paper_b.json gives each value with its unit and source.
struct HybridBearingParams {
  double turns = 120.0;                  ///< N, coil turns
  double coercivity_A_per_m = 796000.0;  ///< H_c of the permanent magnet
  double magnet_length_m = 6e-3;         ///< h_pm, magnet length along its magnetisation
  double air_gap_m = 0.2e-3;             ///< X0, single-side air gap
  double mu0_H_per_m = 4e-7 * 3.14159265358979323846;  ///< vacuum permeability
  double magnet_relative_permeability = 1.05;          ///< mu_r of the magnet
  double pole_area_m2 = 359e-6;                        ///< A, one stator pole face
  double magnet_area_m2 = 916e-6;                      ///< A_pm, magnet face supplying the flux
  double coil_resistance_ohm = 10.7;                   ///< R
  double coil_inductance_H = 22.3e-3;                  ///< L
  double amp_kp_V_per_V = 2.5;                 ///< AMP_KP, proportional gain of the current loop
  double amp_current_feedback_V_per_A = 10.0;  ///< i_co, current-feedback gain of the loop
  double rotor_mass_kg = 20.0;                 ///< m (assumed: not in the paper)
  double passive_stiffness_N_per_m = 0.0;      ///< k_pr of eq (6), same sign convention as k_x
  /// Where the bias force vanishes, from the geometric centre (assumed: not in the paper).
  double magnetic_centre_x_m = 0.0;
  double magnetic_centre_y_m = 0.0;
  double gravity_m_s2 = 9.81;  ///< along -y (spin axis horizontal), carried by a y bias current
};

/// The three coefficients of one axis's active force, eq (3):
/// f_a = own_current * i_a + cross_current * i_other + displacement * a.
struct AxisForceCoefficients {
  double own_current_N_per_A = 0.0;    ///< k_ix for x (eq 4), k_iy for y (eq 5)
  double cross_current_N_per_A = 0.0;  ///< k_iy for x (eq 4), k_yx for y (eq 5); zero if x y = 0
  double displacement_N_per_m = 0.0;   ///< k_x for x (eq 4), k_y for y (eq 5)
};

/// Coefficients of both axes at one rotor position.
struct ForceCoefficients {
  AxisForceCoefficients x;
  AxisForceCoefficients y;
};

/// The parts of one axis's bearing force on the rotor [N]; total is their sum.
struct AxisForce {
  double own_current_N = 0.0;    ///< k_ix i_x (x axis) or k_iy i_y (y axis)
  double cross_current_N = 0.0;  ///< k_iy i_y (x axis) or k_yx i_x (y axis)
  double displacement_N = 0.0;   ///< k_x x (x axis) or k_y y (y axis), about the magnetic centre
  double passive_N = 0.0;        ///< k_pr x (x axis) or k_pr y (y axis), eq (6)
  double total_N = 0.0;
};

struct BearingForce {
  AxisForce x;
  AxisForce y;
};

/// The first-order current loop of eq (7): I/U = K_G / (1 + T_AMP s).
struct CurrentAmplifierConstants {
  double gain_A_per_V = 0.0;     ///< K_G = AMP_KP K_mc / (1 + AMP_KP K_mc i_co)
  double time_constant_s = 0.0;  ///< T_AMP = (L/R) / (1 + AMP_KP K_mc i_co)
};

/// Eq (7) with K_mc = 1/R and T = L/R.
[[nodiscard]] CurrentAmplifierConstants current_amplifier_constants(
    const HybridBearingParams& params) noexcept;

/// The amplifier's input voltage U for a current reference. Controllers command a current
/// reference i_ref [A]; model B drives the amplifier with U = i_ref / K_G, so that the DC gain
/// i / i_ref is exactly 1 and i obeys di/dt = (i_ref - i) / T_AMP.
[[nodiscard]] double amplifier_voltage_for_current_ref(const CurrentAmplifierConstants& amplifier,
                                                       double current_ref_A) noexcept;

/// Eq (8): di/dt = (K_G U - i) / T_AMP.
[[nodiscard]] double amplifier_current_rate(const CurrentAmplifierConstants& amplifier,
                                            double voltage_V, double current_A) noexcept;

/// The bearing of eqs (3)-(6) with its constant groups computed once.
class HybridBearing {
 public:
  explicit HybridBearing(const HybridBearingParams& params) noexcept;

  [[nodiscard]] const HybridBearingParams& params() const noexcept { return params_; }
  /// F_pm = H_c h_pm, the magnet's magnetomotive force [A].
  [[nodiscard]] double magnet_mmf_A() const noexcept { return mmf_A_; }
  /// G_pm = mu0 mu_r A_pm / h_pm, the magnet's permeance [H].
  [[nodiscard]] double magnet_permeance_H() const noexcept { return permeance_H_; }
  [[nodiscard]] const CurrentAmplifierConstants& amplifier() const noexcept { return amplifier_; }

  /// Real-time safe. Eqs (4)/(5) at rotor position (x_m, y_m); the y coefficients are the x
  /// ones with x and y swapped. The formulas hold inside the air gap: a position whose distance
  /// from the magnetic centre exceeds X0 (the rotor would be on the poles, where the
  /// denominator 2 X0^2 - x^2 - y^2 approaches zero) is evaluated on that circle instead.
  [[nodiscard]] ForceCoefficients coefficients(double x_m, double y_m) const noexcept;

  /// Real-time safe. Eq (3) plus the passive force (6), each part separately, on the rotor.
  /// displacement_N is k_x times the displacement from the magnetic centre, passive_N is k_pr
  /// times the displacement from the geometric centre.
  [[nodiscard]] BearingForce force(double x_m, double y_m, double current_x_A,
                                   double current_y_A) const noexcept;

  /// Analysis-time: the Jacobian of the total force (rows f_x, f_y) with respect to
  /// (x, y, i_x, i_y) (columns), at a rotor position and coil currents, passive stiffness
  /// included. Exact to rounding: complex-step differentiation of the analytic eqs (3)-(6).
  [[nodiscard]] Eigen::Matrix<double, 2, 4> force_jacobian(double x_m, double y_m,
                                                           double current_x_A,
                                                           double current_y_A) const noexcept;

  /// Real-time safe. The coil currents (i_x, i_y) that make the total bearing force equal
  /// (force_x_N, force_y_N) at a rotor position, from the 2x2 linear system of eq (3) (the force
  /// is linear in the currents). Returns false, leaving the outputs untouched, if the system is
  /// singular (a position X0 from the magnetic centre along an axis).
  [[nodiscard]] bool currents_for_force(double x_m, double y_m, double force_x_N, double force_y_N,
                                        double& current_x_A, double& current_y_A) const noexcept;

  /// Real-time safe. The currents that hold the rotor still at (x_m, y_m) against gravity
  /// (total force (0, m g)); false as currents_for_force.
  [[nodiscard]] bool equilibrium_currents(double x_m, double y_m, double& current_x_A,
                                          double& current_y_A) const noexcept;

 private:
  HybridBearingParams params_;
  double mmf_A_;
  double permeance_H_;
  double current_group_;       // 4 N F G: numerator constant of k_ix, -k_iy/2
  double displacement_group_;  // (F G)^2 / (mu0 A): numerator constant of k_x
  CurrentAmplifierConstants amplifier_;
};

}  // namespace ambd::plant
