#include "control/plant/runout.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ambd::plant {

Runout::Runout(std::span<const RunoutHarmonic> harmonics) {
  if (harmonics.size() > kMaxRunoutHarmonics) {
    throw std::invalid_argument("at most " + std::to_string(kMaxRunoutHarmonics) +
                                " runout harmonics, got " + std::to_string(harmonics.size()));
  }
  for (const auto& h : harmonics) {
    if (h.order < 1) {
      throw std::invalid_argument("runout harmonic order must be >= 1, got " +
                                  std::to_string(h.order));
    }
    cos_phase_[count_] = std::cos(h.phase_rad);
    sin_phase_[count_] = std::sin(h.phase_rad);
    harmonics_[count_++] = h;
  }
}

Eigen::Vector2d Runout::at(double angle_rad) const noexcept {
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  if (count_ == 0) return r;
  // e^{i k angle} by binary powers of e^{i angle}: one sin/cos per call, not per harmonic.
  const double c1 = std::cos(angle_rad);
  const double s1 = std::sin(angle_rad);
  for (std::size_t i = 0; i < count_; ++i) {
    const auto& h = harmonics_[i];
    double c = 1.0;
    double s = 0.0;
    double base_c = c1;
    double base_s = s1;
    for (unsigned k = static_cast<unsigned>(h.order); k != 0; k >>= 1) {
      if (k & 1U) {
        const double nc = c * base_c - s * base_s;
        s = s * base_c + c * base_s;
        c = nc;
      }
      const double bc = base_c * base_c - base_s * base_s;
      base_s = 2.0 * base_c * base_s;
      base_c = bc;
    }
    // a = k angle + theta: sin a and cos a; y uses sin(a - pi/2) = -cos a.
    const double sin_a = s * cos_phase_[i] + c * sin_phase_[i];
    const double cos_a = c * cos_phase_[i] - s * sin_phase_[i];
    r.x() += h.amplitude_m * sin_a;
    r.y() -= h.amplitude_m * cos_a;
  }
  return r;
}

}  // namespace ambd::plant
