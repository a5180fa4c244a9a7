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
    harmonics_[count_++] = h;
  }
}

Eigen::Vector2d Runout::at(double angle_rad) const noexcept {
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < count_; ++i) {
    const auto& h = harmonics_[i];
    const double a = h.order * angle_rad + h.phase_rad;
    // sin(a - pi/2) = -cos(a)
    r.x() += h.amplitude_m * std::sin(a);
    r.y() -= h.amplitude_m * std::cos(a);
  }
  return r;
}

}  // namespace ambd::plant
