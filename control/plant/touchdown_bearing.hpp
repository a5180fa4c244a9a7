#pragma once
// The touchdown (backup) bearing of one bearing plane: a ring at the radial clearance that
// catches the rotor when it leaves the magnetic bearing's working range.
#include <Eigen/Core>

namespace ambd::plant {

struct TouchdownParams {
  double clearance_m = 250e-6;        ///< radial clearance: contact when sqrt(x^2 + y^2) exceeds it
  double stiffness_N_m = 1e8;         ///< contact spring on the penetration depth
  double damping_N_s_m = 2e4;         ///< contact damper on the penetration rate
  double friction_coefficient = 0.1;  ///< Coulomb coefficient between journal and ring
  double journal_radius_m = 0.025;    ///< rotor radius at the ring: surface speed = Omega * R
  /// Sliding speed above which friction is the full Coulomb force; below it the force ramps
  /// linearly through zero (a regularisation: a sign() would make the ODE discontinuous).
  double slip_speed_m_s = 1e-3;
  /// Hysteresis of the contact counter (see ContactCounter) [m].
  double rearm_gap_m = 25e-6;
};

/// The force of the ring on the rotor at one plane.
struct ContactForce {
  Eigen::Vector2d force_N = Eigen::Vector2d::Zero();  ///< on the rotor, (x, y)
  double normal_N = 0.0;    ///< normal (radial, inward) force magnitude, >= 0
  bool in_contact = false;  ///< radial excursion beyond the clearance
};

/// Contact model. With r = |(x, y)| the journal centre's radial excursion, n = (x, y) / r
/// the outward normal and t = (-n_y, n_x) the tangent in the direction of positive spin:
///   penetration d = r - clearance; in contact when d > 0;
///   normal force N = max(0, k d + c d')      (no adhesion: the ring only pushes);
///   sliding speed s = v . t + Omega R        (journal surface at the contact point);
///   friction F_t = -mu N clamp(s / slip_speed, -1, 1), opposing the sliding;
///   force on the rotor = -N n + F_t t.
/// The ring is fixed (its inner race is not modelled as spinning up).
class TouchdownBearing {
 public:
  TouchdownBearing() = default;
  explicit TouchdownBearing(const TouchdownParams& params) noexcept : p_(params) {}

  /// Real-time safe. Contact force for journal position position_m and velocity
  /// velocity_m_s at this plane, with the rotor spinning at spin_rad_s (positive: from +x
  /// towards +y).
  [[nodiscard]] ContactForce force(const Eigen::Vector2d& position_m,
                                   const Eigen::Vector2d& velocity_m_s,
                                   double spin_rad_s) const noexcept;

  [[nodiscard]] const TouchdownParams& params() const noexcept { return p_; }

 private:
  TouchdownParams p_;
};

}  // namespace ambd::plant
