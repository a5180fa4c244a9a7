#pragma once
// The timed command vocabulary shared by scenarios ("commands", docs/scenario.md) and operator
// scripts (`ambd run --script`, docs/daemon.md): one reader, so both take the same keys.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "control/controllers/compensation_control.hpp"
#include "control/controllers/stiffness_identification_control.hpp"
#include "control/dsp/stepped_sine.hpp"
#include "control/plant/plant.hpp"
#include "daemon/config/json_reader.hpp"

namespace ambd::config {

/// What a timed command does.
enum class CommandKind {
  kLevitate,       ///< coils on; the reference ramps from the present position to the centre
  kLand,           ///< the reference ramps back to where levitation started, then coils off
  kReference,      ///< step the position reference of one axis
  kReferenceSine,  ///< a sinusoidal position reference on one axis (added to the static one)
  // To a controller with harmonic compensation (control::CompensationControl):
  kEnableCompensation,   ///< switch the configured compensation parts on
  kDisableCompensation,  ///< drop to PID only (bumpless)
  kCalibrateRunout,      ///< slow-roll runout calibration for duration_s, then use the table
  kSetNotchTheta,        ///< new notch phase theta_rad on every bearing plane
  /// Test currents under the PID, then k_x and k_i per axis (control::StiffnessIdentification-
  /// Control); the controller adopts them for its stiffness compensation.
  kIdentifyStiffness,
  // Operator commands to the supervisor (supervised scenarios only; levitate, land and
  // enable/disable_compensation are operator commands there too).
  kSetSpeed,  ///< the motor's speed target speed_hz
  kReset,     ///< faulted -> idle
  /// A live parameter change (daemon/config/live_params.hpp): params, a merge patch of the
  /// params object, through the same validation and mailbox as PATCH /api/v1/params.
  kSetParams,
  /// A stepped-sine sensitivity measurement while levitated (supervised scenarios only;
  /// daemon/rt/excitation.hpp, docs/commissioning.md).
  kMeasureSensitivity,
};

/// measure_sensitivity's keys.
struct SensitivityRequest {
  std::uint32_t axis_mask = 0;  ///< "axes" (default: all)
  double from_hz = 10.0;
  double to_hz = 2000.0;
  double points_per_decade = 20.0;
  double amplitude_m = 2e-6;  ///< at the controller's input
  control::SteppedSineSettings settings{};
};

struct TimedCommand {
  double t_s = 0.0;
  CommandKind kind = CommandKind::kLevitate;
  std::string name;          ///< as written in the scenario, for events
  double ramp_s = 0.0;       ///< levitate, land
  std::size_t axis = 0;      ///< reference, reference_sine
  double value_m = 0.0;      ///< reference
  double amplitude_m = 0.0;  ///< reference_sine
  double frequency_hz = 0.0;
  double duration_s = 0.0;                  ///< calibrate_runout
  std::optional<double> theta_rad;          ///< set_notch_theta (and/or conical_theta_rad)
  std::optional<double> conical_theta_rad;  ///< set_notch_theta, a modal notch's conical phase
  double speed_hz = 0.0;                    ///< set_speed
  control::StiffnessIdentificationRequest identification;  ///< identify_stiffness
  nlohmann::json params;                                   ///< set_params: the patch
  std::string why;                                         ///< set_params: the reason logged
  SensitivityRequest sensitivity;                          ///< measure_sensitivity
};

/// One entry of a "commands" list (docs/scenario.md): t_s within [0, duration_s], the command
/// and its keys, checked against the plant (axis names) and the controller (compensation
/// commands need one). supervised: the operator-command form (set_speed, reset; no reference,
/// set_notch_theta or identify_stiffness). Throws config::ConfigError naming the key.
TimedCommand read_command(config::ObjectReader r, const plant::Plant& plant, double duration_s,
                          const control::CompensationControl* compensation, bool supervised);

}  // namespace ambd::config
