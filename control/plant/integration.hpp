#pragma once
// How a built-in plant integrates its dynamics over a control period (docs/plant.md,
// Integration).

namespace ambd::plant {

enum class Integration {
  /// One ExactLinearStep per period while the rotor is clear of the ring (ring_margin_m), RK4
  /// sub-steps near it and in contact. The default.
  kExactAwayFromRing,
  /// RK4 sub-steps always (the reference the exact steps are tested against).
  kRk4Only,
};

}  // namespace ambd::plant
