#pragma once
// The displacement probes and current sensors of one bearing plane, as the rig's ADC reads
// them: the true value plus runout (displacement only) plus white Gaussian noise from a
// seeded generator, so a run is reproducible bit for bit with the same seed.
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "control/plant/normal_generator.hpp"
#include "control/plant/runout.hpp"

namespace ambd::plant {

struct SensorNoiseParams {
  double displacement_rms_m = 0.0;  ///< rms of the white noise on each displacement channel
  double current_rms_A = 0.0;       ///< rms of the white noise on each current channel
};

/// One plane: an x and a y displacement channel and an x and a y current channel. Each call
/// draws fresh noise (a channel pair with zero rms draws none); the draw order (x then y) is
/// part of the reproducibility contract.
/// The deviates come from NormalGenerator (ziggurat on std::mt19937_64), whose sequence
/// does not depend on the standard library.
class Sensor {
 public:
  Sensor(const Runout& runout, const SensorNoiseParams& noise, std::uint64_t seed)
      : runout_(runout), noise_(noise), gauss_(seed) {}

  /// Real-time safe. Sensed displacement x_s = x + runout(angle) + noise [m].
  [[nodiscard]] Eigen::Vector2d displacement_m(const Eigen::Vector2d& true_m,
                                               double angle_rad) noexcept {
    return displacement_m(true_m, Eigen::Vector2d(std::cos(angle_rad), std::sin(angle_rad)));
  }

  /// Real-time safe. The same from the angle's phasor (cos angle, sin angle), e.g. from
  /// RotorKinematics::phasor(), without trigonometry.
  [[nodiscard]] Eigen::Vector2d displacement_m(const Eigen::Vector2d& true_m,
                                               const Eigen::Vector2d& angle_phasor) noexcept {
    Eigen::Vector2d s = true_m + runout_.at(angle_phasor);
    if (noise_.displacement_rms_m != 0.0) {
      s.x() += noise_.displacement_rms_m * gauss_();
      s.y() += noise_.displacement_rms_m * gauss_();
    }
    return s;
  }

  /// Real-time safe. Measured coil currents i + noise [A].
  [[nodiscard]] Eigen::Vector2d current_A(const Eigen::Vector2d& true_A) noexcept {
    Eigen::Vector2d s = true_A;
    if (noise_.current_rms_A != 0.0) {
      s.x() += noise_.current_rms_A * gauss_();
      s.y() += noise_.current_rms_A * gauss_();
    }
    return s;
  }

  [[nodiscard]] const Runout& runout() const noexcept { return runout_; }
  [[nodiscard]] const SensorNoiseParams& noise() const noexcept { return noise_; }

 private:
  Runout runout_;
  SensorNoiseParams noise_;
  NormalGenerator gauss_;
};

/// A second, independent seed derived from seed (splitmix64), for a plant's further planes.
[[nodiscard]] constexpr std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace ambd::plant
