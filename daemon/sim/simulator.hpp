#pragma once
// Runs a scenario: plant + controller at the control rate, faster than real time and
// deterministically, and gathers what the report needs.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/design/step_response.hpp"
#include "daemon/sim/scenario.hpp"
#include "daemon/sim/touchdown_report.hpp"

namespace ambd::sim {

/// A rotor displacement this large means the rotor has left any bearing: the run diverged
/// (a plant with a soft or absent touchdown model can otherwise run on to 1e300 m). The plain
/// simulator judges the sensed displacement, a supervised run the true position (its sensors
/// may be faulted on purpose).
inline constexpr double kDivergedDisplacement_m = 0.01;

struct WindowResult {
  std::string name;
  double from_s = 0.0;
  double to_s = 0.0;
  double rotor_hz = 0.0;  ///< mean speed over the window, the base of its harmonics
  std::vector<int> orders;
  /// signal -> amplitude [dB re 1 SI unit] per harmonic order (NaN where not measurable).
  std::map<std::string, std::map<int, double>> harmonics_db;
  std::map<std::string, double> peak;  ///< max |value|
  std::map<std::string, double> rms;   ///< root mean square (mean not removed)
  std::map<std::string, double> mean;
  std::map<std::string, double> min;
  std::map<std::string, double> max;
  std::map<std::string, double> max_step;  ///< max |x_k - x_{k-1}| over the window
  /// When the window asks for it (ReportWindow::step_response).
  std::optional<StepResponseSpec> step_spec;
  control::StepResponseFigures step;
};

struct Event {
  double t_s = 0.0;
  std::string type;
  nlohmann::json detail = nlohmann::json::object();
};

/// One contact with the touchdown bearing (supervised runs).
struct Touchdown {
  double t_s = 0.0;
  double radial_speed_m_s = 0.0;  ///< the rotor's radial speed over the period before contact
  std::string state;              ///< the supervisor's state then
};

/// What a supervised run adds to the report ("supervised" in docs/scenario.md).
struct SupervisedSummary {
  std::string worst_zone = "A";               ///< worst ISO zone judged while levitated
  std::map<std::string, double> zone_time_s;  ///< time in each zone while levitated
  double max_displacement_fraction = 0.0;     ///< peak plane radius / clearance, levitated
  double max_command_step_A = 0.0;            ///< max |i_ref,k - i_ref,k-1|, coils on
  std::map<std::string, double> max_command_step_A_by_state;  ///< by the state at k
  std::uint64_t periods = 0;
  std::uint64_t bad_samples = 0;
  std::uint64_t non_finite_commands = 0;  ///< raw controller outputs the limiter zeroed
  std::uint64_t non_finite_applied = 0;   ///< non-finite currents that reached the rig: 0
  std::uint64_t overruns = 0;
  std::vector<Touchdown> touchdowns;
  std::uint32_t ring_contacts = 0;     ///< the supervisor's contacts with the ring while levitated
  std::optional<double> diverged_t_s;  ///< the controller's divergence flag first set
  std::optional<double> fallback_t_s;  ///< the supervisor's compensating -> fallback
  std::optional<double> fade_complete_t_s;  ///< the harmonic weight reached 0 after it
  std::optional<double> handover_step_A;    ///< the command step in the fallback's first period
};

struct SimulationResult {
  std::string scenario;
  bool ok = true;
  std::string reason;  ///< why the run failed, when !ok
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double control_rate_hz = 0.0;
  std::string final_state;
  int touchdowns = 0;
  std::vector<RingReport> touchdown_rings;  ///< at the end of the run
  std::vector<std::string> signal_names;
  std::vector<WindowResult> windows;
  std::vector<Event> events;
  std::optional<SupervisedSummary> supervised;
  /// measure_sensitivity's reports (sensitivity_measurement.hpp); null: none asked for.
  nlohmann::json measurements;
};

/// Runs the whole scenario (a supervised one through run_supervised, supervised_run.hpp).
/// Never throws for a diverging run: it stops and reports !ok.
SimulationResult run_scenario(Scenario& scenario);

/// The report as JSON (schema in docs/scenario.md).
nlohmann::json to_json(const SimulationResult& result);

/// A short human-readable summary for the terminal.
std::string summary_text(const SimulationResult& result);

}  // namespace ambd::sim
