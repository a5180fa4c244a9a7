#pragma once
// One injected fault, in the spirit of PX4's `failure` command: a component, a kind, when and
// for how long. Scheduled from a scenario's "faults" or, at run time, from the daemon config's
// "fault_injection" (docs/scenario.md, "Faults"); FaultInjector applies them.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace ambd::daemon {

enum class FaultComponent : std::uint8_t {
  kDisplacementSensor,  ///< one axis's displacement reading
  kCurrentSensor,       ///< one axis's coil-current reading
  kSpeedSignal,         ///< the measured speed
  kAmplifier,           ///< one axis's power amplifier (the current the coil gets)
  kUnbalance,           ///< the rotor's unbalance (a blade loss)
  kLoop,                ///< the control loop itself (its timing)
};

enum class FaultKind : std::uint8_t {
  kOff,           ///< sensors read 0 (the speed NaN: no pulses); amplifier: dead channel (0 A)
  kStuck,         ///< the reading holds the value it had when the fault began
  kGarbage,       ///< NaN, or uniform random in +-value when value is given
  kNoise,         ///< normal noise of rms sigma added (a noise burst)
  kDelayed,       ///< the reading delay_samples periods old
  kIntermittent,  ///< "off" for duty * period_s of every period_s, healthy in between
  kSaturation,    ///< amplifier: its output clipped to +-limit_A
  kStep,          ///< unbalance: an added eccentricity_m at phase_rad, from t_s on
  kOverrun,       ///< loop: each period's work takes extra_s longer
  kStall,         ///< loop: no period runs for duration_s (the command is held)
};

struct FaultSpec {
  double t_s = 0.0;
  double duration_s = std::numeric_limits<double>::infinity();  ///< inf: to the end
  FaultComponent component = FaultComponent::kDisplacementSensor;
  std::size_t axis = 0;  ///< sensors and amplifier
  FaultKind kind = FaultKind::kOff;
  double value = std::numeric_limits<double>::quiet_NaN();  ///< garbage amplitude (NaN: NaN)
  double sigma = 0.0;                                       ///< noise rms, the reading's unit
  std::size_t delay_samples = 1;                            ///< delayed
  double period_s = 0.01;                                   ///< intermittent cycle
  double duty = 0.5;                                        ///< intermittent: fraction out
  double limit_A = 0.0;                                     ///< saturation
  double eccentricity_m = 0.0;                              ///< unbalance step
  double phase_rad = 0.0;                                   ///< unbalance step
  double extra_s = 0.0;                                     ///< overrun

  [[nodiscard]] bool active_at(double t_s_now) const noexcept {
    return t_s_now >= t_s && t_s_now < t_s + duration_s;
  }
};

inline constexpr std::size_t kMaxFaults = 32;
inline constexpr std::size_t kMaxFaultDelaySamples = 4096;

[[nodiscard]] std::string_view to_string(FaultComponent c) noexcept;
[[nodiscard]] std::string_view to_string(FaultKind k) noexcept;
/// Why the fault cannot be injected (a kind that does not apply to the component, an axis
/// beyond axes, a parameter out of range), or an empty string. Not real-time safe.
[[nodiscard]] std::string fault_problem(const FaultSpec& f, std::size_t axes);

}  // namespace ambd::daemon
