#pragma once
// Types shared by every controller and plant: fixed-capacity per-axis arrays, so the
// hot path never allocates.
#include <array>
#include <cstddef>

namespace ambd::control {

/// The most radial axes a plant or controller handles: two bearing planes, x and y each.
inline constexpr std::size_t kMaxAxes = 4;

/// One value per radial axis; entries past the plant's axis count are unused (zero).
using AxisArray = std::array<double, kMaxAxes>;

/// What the controller sees of the rig at one sampling instant (sampled, then held).
struct Measurement {
  AxisArray displacement_m{};  ///< sensed displacement from the bearing centre, per axis
  AxisArray current_A{};       ///< measured control current, per axis
  double angle_rad = 0.0;      ///< rotor angle since the once-per-revolution mark, [0, 2 pi)
  double speed_hz = 0.0;       ///< measured rotor speed
  bool once_per_rev = false;   ///< true on the sample where the once-per-revolution mark passed
};

}  // namespace ambd::control
