#pragma once
// A simulation scenario: what `ambd simulate SCENARIO.json` runs. The schema is documented in
// docs/scenario.md; every key is checked and unknown keys are errors.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/compensation_control.hpp"
#include "control/controller.hpp"
#include "control/plant/plant.hpp"
#include "control/stiffness_identification_control.hpp"
#include "daemon/fault_spec.hpp"
#include "daemon/json_reader.hpp"
#include "daemon/rt_loop.hpp"
#include "supervisor/config.hpp"

namespace ambd::sim {

/// One point of the piecewise-linear speed profile.
struct SpeedPoint {
  double t_s = 0.0;
  double hz = 0.0;
};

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
};

/// A scenario with "supervisor": the daemon's period (daemon::RtLoop) on a sim rig, the
/// commands as operator commands (docs/scenario.md, "Supervised runs").
struct SupervisedSetup {
  supervisor::SupervisorConfig config;
  daemon::LoopConfig loop;            ///< limiter and sanity checks (rate: the scenario's)
  double motor_accel_hz_per_s = 0.0;  ///< the sim motor's limit (default: the supervisor's)
};

/// One entry of a "commands" list (docs/scenario.md): t_s within [0, duration_s], the command
/// and its keys, checked against the plant (axis names) and the controller (compensation
/// commands need one). supervised: the operator-command form (set_speed, reset; no reference,
/// set_notch_theta or identify_stiffness). Throws config::ConfigError naming the key.
TimedCommand read_command(config::ObjectReader r, const plant::Plant& plant, double duration_s,
                          const control::CompensationControl* compensation, bool supervised);

/// Step-response figures of one signal over a window that starts at the step.
struct StepResponseSpec {
  std::string signal;
  double target = 0.0;  ///< the commanded value, in the signal's unit
  double band = 0.02;   ///< settling band, fraction of the settled change
};

/// A report window: statistics and harmonics of every signal between from_s and to_s.
struct ReportWindow {
  std::string name;
  double from_s = 0.0;
  double to_s = 0.0;
  std::vector<int> harmonics;
  std::optional<StepResponseSpec> step_response;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string path;
  double duration_s = 0.0;
  std::uint64_t seed = 0;
  double control_rate_hz = 10000.0;
  int computation_delay_samples = 1;
  std::unique_ptr<plant::Plant> plant;
  std::unique_ptr<control::Controller> controller;
  std::vector<SpeedPoint> speed_profile;
  std::vector<TimedCommand> commands;
  std::vector<ReportWindow> windows;
  std::optional<SupervisedSetup> supervised;  ///< "supervisor" given
  std::vector<daemon::FaultSpec> faults;      ///< "faults" (supervised runs only)

  [[nodiscard]] double control_period_s() const { return 1.0 / control_rate_hz; }
  /// Speed of the profile at t (held constant before the first and after the last point).
  [[nodiscard]] double speed_hz_at(double t_s) const noexcept;
};

/// Reads, validates and builds a scenario (plant and controller included). Throws
/// config::ConfigError with file, line, key and rule for anything wrong.
Scenario load_scenario(const std::string& path);

}  // namespace ambd::sim
