#pragma once
// Evaluation zones of ISO 14839 for active magnetic bearing rotors.
#include <string_view>

namespace ambd::control {

/// Zones A (best) to D (unacceptable).
enum class IsoZone { kA, kB, kC, kD };

[[nodiscard]] std::string_view to_string(IsoZone zone) noexcept;

/// ISO 14839-3 stability zone from the peak of the output sensitivity function [dB]:
/// A/B at 9.5 dB (|S| = 3), B/C at 12 dB (4), C/D at 14 dB (5).
[[nodiscard]] IsoZone sensitivity_zone(double peak_sensitivity_db) noexcept;

/// Displacement-zone limits of ISO 14839-2 as fractions of the minimum clearance.
struct DisplacementZoneLimits {
  double ab = 0.3;  ///< A/B boundary
  double bc = 0.4;  ///< B/C boundary
  double cd = 0.5;  ///< C/D boundary
};

/// ISO 14839-2 vibration zone of a peak displacement against the minimum clearance.
[[nodiscard]] IsoZone displacement_zone(double peak_displacement_m, double min_clearance_m,
                                        const DisplacementZoneLimits& limits = {}) noexcept;

}  // namespace ambd::control
