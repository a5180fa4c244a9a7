#include "control/plant/touchdown_bearing.hpp"

#include <algorithm>
#include <cmath>

namespace ambd::plant {

ContactForce TouchdownBearing::force(const Eigen::Vector2d& position_m,
                                     const Eigen::Vector2d& velocity_m_s,
                                     double spin_rad_s) const noexcept {
  ContactForce out;
  // The common case, well inside the ring, without a square root.
  const double clearance2 = p_.clearance_m * p_.clearance_m;
  if (!(position_m.squaredNorm() > clearance2)) return out;
  const double r = position_m.norm();
  const double penetration_m = r - p_.clearance_m;
  if (!(penetration_m > 0.0)) return out;  // also false for NaN: no contact force from NaN
  out.in_contact = true;
  const Eigen::Vector2d n = position_m / r;
  const Eigen::Vector2d t(-n.y(), n.x());
  const double penetration_rate_m_s = velocity_m_s.dot(n);
  out.normal_N =
      std::max(0.0, p_.stiffness_N_m * penetration_m + p_.damping_N_s_m * penetration_rate_m_s);
  const double sliding_m_s = velocity_m_s.dot(t) + spin_rad_s * p_.journal_radius_m;
  const double friction_N = -p_.friction_coefficient * out.normal_N *
                            std::clamp(sliding_m_s / p_.slip_speed_m_s, -1.0, 1.0);
  out.force_N = -out.normal_N * n + friction_N * t;
  return out;
}

}  // namespace ambd::plant
