#pragma once
// The supervisor's states and the controller mode each one commands.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace ambd::supervisor {

enum class State : std::uint8_t {
  kIdle,          ///< coils off, rotor on the touchdown bearings; where every start begins
  kLevitating,    ///< coils on (PID); the reference ramps from the touchdown position to the centre
  kLevitated,     ///< PID at the centre
  kCompensating,  ///< PID + harmonic compensation, theta scheduled by the measured speed
  kFallback,      ///< PID only after the harmonic compensation diverged; retry policy
  kLanding,       ///< the reference ramps back to the touchdown position, then coils off
  /// A landing after some axes' sensors failed: those axes' coils off (no force, no negative
  /// stiffness), the others land by the landing ramp, then coils off.
  kDegradedLanding,
  kFaulted,  ///< tripped, coils off; only an operator reset leaves it
};
inline constexpr std::size_t kStateCount = 8;

/// What the controller is to run this period.
enum class ControllerMode : std::uint8_t {
  kOff,           ///< coils off: command zero current
  kPid,           ///< the PID alone (harmonic parts fading out, see Decision::compensation_weight)
  kCompensating,  ///< the PID with the enabled harmonic parts, adapting
};

/// The harmonic parts compensation runs (paper A: adaptive notch, repetitive control,
/// displacement-stiffness compensation).
struct CompensationParts {
  bool notch = true;
  bool repetitive = true;
  bool stiffness = true;  ///< fed by the notch's estimate: needs notch

  [[nodiscard]] bool any() const noexcept { return notch || repetitive || stiffness; }
  friend bool operator==(const CompensationParts&, const CompensationParts&) = default;
};

[[nodiscard]] std::string_view to_string(State state) noexcept;
[[nodiscard]] std::string_view to_string(ControllerMode mode) noexcept;

}  // namespace ambd::supervisor
