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
      : me_kg_m_(params.mass_kg * params.eccentricity_m),
        cos_phase_(std::cos(params.phase_rad)),
        sin_phase_(std::sin(params.phase_rad)) {}

  /// Real-time safe. The force's magnitude m e W^2 [N].
  [[nodiscard]] double amplitude_N(double omega_rad_s) const noexcept {
    return me_kg_m_ * omega_rad_s * omega_rad_s;
  }

  /// Real-time safe. Force on the rotor [N] at rotor angle angle_rad and speed omega_rad_s.
  [[nodiscard]] Eigen::Vector2d force_N(double angle_rad, double omega_rad_s) const noexcept {
    return force_N(Eigen::Vector2d(std::cos(angle_rad), std::sin(angle_rad)), omega_rad_s);
  }

  /// Real-time safe. The same from the angle's phasor (cos angle, sin angle), e.g. from
  /// StagePhasors, without trigonometry.
  [[nodiscard]] Eigen::Vector2d force_N(const Eigen::Vector2d& angle_phasor,
                                        double omega_rad_s) const noexcept {
    const double amplitude_N = me_kg_m_ * omega_rad_s * omega_rad_s;
    const double c = angle_phasor.x() * cos_phase_ - angle_phasor.y() * sin_phase_;
    const double s = angle_phasor.y() * cos_phase_ + angle_phasor.x() * sin_phase_;
    return {amplitude_N * c, amplitude_N * s};
  }

 private:
  double me_kg_m_ = 0.0;
  double cos_phase_ = 1.0;
  double sin_phase_ = 0.0;
};

}  // namespace ambd::plant
