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
    const int previous = count_ == 0 ? 0 : harmonics_[count_ - 1].order;
    restart_[count_] = h.order < previous;
    step_[count_] = static_cast<unsigned>(restart_[count_] ? h.order : h.order - previous);
    harmonics_[count_++] = h;
  }
}

Eigen::Vector2d Runout::at(double angle_rad) const noexcept {
  if (count_ == 0) return Eigen::Vector2d::Zero();
  return at(Eigen::Vector2d(std::cos(angle_rad), std::sin(angle_rad)));
}

Eigen::Vector2d Runout::at(const Eigen::Vector2d& angle_phasor) const noexcept {
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  // e^{i k angle} from the previous harmonic's by a binary power of e^{i angle}: no
  // trigonometry, and a multiplication or two per harmonic for ascending orders.
  double c = 1.0;
  double s = 0.0;
  for (std::size_t i = 0; i < count_; ++i) {
    if (restart_[i]) {
      c = 1.0;
      s = 0.0;
    }
    double base_c = angle_phasor.x();
    double base_s = angle_phasor.y();
    for (unsigned k = step_[i]; k != 0; k >>= 1) {
      if (k & 1U) {
        const double nc = c * base_c - s * base_s;
        s = s * base_c + c * base_s;
        c = nc;
      }
      if (k > 1U) {
        const double bc = base_c * base_c - base_s * base_s;
        base_s = 2.0 * base_c * base_s;
        base_c = bc;
      }
    }
    // a = k angle + theta: sin a and cos a; y uses sin(a - pi/2) = -cos a.
    const auto& h = harmonics_[i];
    const double sin_a = s * cos_phase_[i] + c * sin_phase_[i];
    const double cos_a = c * cos_phase_[i] - s * sin_phase_[i];
    r.x() += h.amplitude_m * sin_a;
    r.y() -= h.amplitude_m * cos_a;
  }
  return r;
}

}  // namespace ambd::plant
