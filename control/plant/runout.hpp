#pragma once
// Sensor runout: what a displacement probe reads from the target's own out-of-roundness and
// electrical non-uniformity. It turns with the rotor but is not a motion of the rotor.
#include <array>
#include <cstddef>
#include <span>

#include <Eigen/Core>

namespace ambd::plant {

/// The most runout harmonics one sensor plane carries.
inline constexpr std::size_t kMaxRunoutHarmonics = 8;

struct RunoutHarmonic {
  int order = 1;             ///< k: multiple of the rotor angle (k >= 1)
  double amplitude_m = 0.0;  ///< c_k
  double phase_rad = 0.0;    ///< theta_k
};

/// Runout of one sensor plane, in the convention of paper A eq (6):
///   x_r = sum_k c_k sin(k angle + theta_k),
///   y_r = sum_k c_k sin(k angle + theta_k - pi/2)   (y lags x by 90 degrees, harmonic by
///                                                    harmonic: forward-circular runout).
class Runout {
 public:
  Runout() = default;
  /// Throws std::invalid_argument for more than kMaxRunoutHarmonics harmonics or an order < 1
  /// (construction time only).
  explicit Runout(std::span<const RunoutHarmonic> harmonics);

  /// Real-time safe. Runout (x, y) [m] at rotor angle angle_rad.
  [[nodiscard]] Eigen::Vector2d at(double angle_rad) const noexcept;
  /// Real-time safe. The same from the angle's phasor (cos angle, sin angle), without
  /// trigonometry.
  [[nodiscard]] Eigen::Vector2d at(const Eigen::Vector2d& angle_phasor) const noexcept;

  [[nodiscard]] std::span<const RunoutHarmonic> harmonics() const noexcept {
    return {harmonics_.data(), count_};
  }

 private:
  std::array<RunoutHarmonic, kMaxRunoutHarmonics> harmonics_{};
  std::array<double, kMaxRunoutHarmonics> cos_phase_{};  ///< cos(theta_k), sin(theta_k):
  std::array<double, kMaxRunoutHarmonics> sin_phase_{};  ///< at() needs no trig per harmonic
  /// e^{i k angle} is the previous harmonic's power times e^{i step angle} (k = 1, 3, 5:
  /// steps 1, 2, 2), restarting from 1 where the orders do not ascend.
  std::array<unsigned, kMaxRunoutHarmonics> step_{};
  std::array<bool, kMaxRunoutHarmonics> restart_{};
  std::size_t count_ = 0;
};

}  // namespace ambd::plant
