#pragma once
// The displacement probes and current sensors of one bearing plane, as the rig's ADC reads
// them: the true value plus runout (displacement only) plus white Gaussian noise from a
// seeded generator, so a run is reproducible bit for bit with the same seed.
#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "control/plant/runout.hpp"

namespace ambd::plant {

struct SensorNoiseParams {
  double displacement_rms_m = 0.0;  ///< rms of the white noise on each displacement channel
  double current_rms_A = 0.0;       ///< rms of the white noise on each current channel
};

/// One plane: an x and a y displacement channel and an x and a y current channel. Each call
/// draws fresh noise; the draw order (x then y) is part of the reproducibility contract.
/// Determinism holds for one standard library (std::normal_distribution is not specified
/// bit for bit across implementations); the generator is std::mt19937_64, which is.
class Sensor {
 public:
  Sensor(const Runout& runout, const SensorNoiseParams& noise, std::uint64_t seed)
      : runout_(runout), noise_(noise), rng_(seed) {}

  /// Real-time safe. Sensed displacement x_s = x + runout(angle) + noise [m].
  [[nodiscard]] Eigen::Vector2d displacement_m(const Eigen::Vector2d& true_m,
                                               double angle_rad) noexcept {
    Eigen::Vector2d s = true_m + runout_.at(angle_rad);
    s.x() += noise_.displacement_rms_m * gauss_(rng_);
    s.y() += noise_.displacement_rms_m * gauss_(rng_);
    return s;
  }

  /// Real-time safe. Measured coil currents i + noise [A].
  [[nodiscard]] Eigen::Vector2d current_A(const Eigen::Vector2d& true_A) noexcept {
    Eigen::Vector2d s = true_A;
    s.x() += noise_.current_rms_A * gauss_(rng_);
    s.y() += noise_.current_rms_A * gauss_(rng_);
    return s;
  }

  [[nodiscard]] const Runout& runout() const noexcept { return runout_; }
  [[nodiscard]] const SensorNoiseParams& noise() const noexcept { return noise_; }

 private:
  Runout runout_;
  SensorNoiseParams noise_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

/// A second, independent seed derived from seed (splitmix64), for a plant's further planes.
[[nodiscard]] constexpr std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace ambd::plant
