#pragma once
// A simulation scenario: what `ambd simulate SCENARIO.json` runs. The schema is documented in
// docs/scenario.md; every key is checked and unknown keys are errors.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/controllers/compensation_control.hpp"
#include "control/controllers/controller.hpp"
#include "control/controllers/stiffness_identification_control.hpp"
#include "control/plant/plant.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/timed_command.hpp"
#include "daemon/rig/fault_spec.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "supervisor/config.hpp"

namespace ambd::sim {

/// One point of the piecewise-linear speed profile.
struct SpeedPoint {
  double t_s = 0.0;
  double hz = 0.0;
};

/// A scenario with "supervisor": the daemon's period (daemon::RtLoop) on a sim rig, the
/// commands as operator commands (docs/scenario.md, "Supervised runs").
struct SupervisedSetup {
  supervisor::SupervisorConfig config;
  daemon::LoopConfig loop;            ///< limiter and sanity checks (rate: the scenario's)
  double motor_accel_hz_per_s = 0.0;  ///< the sim motor's limit (default: the supervisor's)
};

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
  /// The params file's plant without the plant section's "overrides": the design model a
  /// measure_sensitivity step is compared with (built only for such a step).
  std::unique_ptr<plant::Plant> model_plant;
  std::unique_ptr<control::Controller> controller;
  std::vector<SpeedPoint> speed_profile;
  std::vector<config::TimedCommand> commands;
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
