#pragma once
// The shape of paper B's LQR (which Riccati equation, how many states per axis): what the
// controller needs to know of its design to run the gain it is given.
namespace ambd::control {

/// Which Riccati equation the gains come from.
enum class LqrForm {
  /// Paper B as written: the continuous ARE (18) on x'' = phi per axis, states [x, x'],
  /// Phi = -K [x, x'] (K is 2 x 4 over [x, x', y, y']).
  kContinuous,
  /// The sampled loop as it runs: per axis the double integrator driven through the
  /// amplifier inverse (the realised acceleration reaches phi_k exponentially, with the
  /// amplifier's time constant, over the period that starts delay_samples after sampling) and
  /// the computation delay; states [x, x', phi_{k-1}, ..., phi_{k-1-delay}], weights Q Ts and
  /// R Ts (the sampled cost), discrete ARE.
  kDiscrete,
};

inline constexpr int kMaxDelaySamples = 3;
/// States of one axis in the discrete design: x, x' and delay + 1 past accelerations.
[[nodiscard]] constexpr int decoupled_states_per_axis(LqrForm form, int delay_samples) noexcept {
  return form == LqrForm::kContinuous ? 2 : 3 + delay_samples;
}
inline constexpr int kMaxStatesPerAxis = 3 + kMaxDelaySamples;

}  // namespace ambd::control
