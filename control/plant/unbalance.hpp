#pragma once
// Mass unbalance: a mass whose centre sits eccentricity_m off the spin axis, seen as a force
// rotating with the rotor.
#include <cmath>

#include <Eigen/Core>

namespace ambd::plant {

struct UnbalanceParams {
  double mass_kg = 0.0;         ///< the mass carrying the eccentricity (the rotor, or a share)
  double eccentricity_m = 0.0;  ///< distance of its centre of mass from the spin axis
  double phase_rad = 0.0;       ///< angle of the heavy spot from the once-per-rev mark
};

/// f = m e W^2 [cos(angle + phase), sin(angle + phase)]: x leads, y lags it by 90 degrees
/// (paper A eq (3)). The angular-acceleration term m e W' [-sin, cos] is left out: the drive
/// changes speed slowly compared with a revolution.
class Unbalance {
 public:
  Unbalance() = default;
  explicit Unbalance(const UnbalanceParams& params) noexcept
      : me_kg_m_(params.mass_kg * params.eccentricity_m), phase_rad_(params.phase_rad) {}

  /// Real-time safe. Force on the rotor [N] at rotor angle angle_rad and speed omega_rad_s.
  [[nodiscard]] Eigen::Vector2d force_N(double angle_rad, double omega_rad_s) const noexcept {
    const double amplitude_N = me_kg_m_ * omega_rad_s * omega_rad_s;
    const double a = angle_rad + phase_rad_;
    return {amplitude_N * std::cos(a), amplitude_N * std::sin(a)};
  }

 private:
  double me_kg_m_ = 0.0;
  double phase_rad_ = 0.0;
};

}  // namespace ambd::plant
