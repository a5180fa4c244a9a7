#pragma once
// Runs a scenario: plant + controller at the control rate, faster than real time and
// deterministically, and gathers what the report needs.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/step_response.hpp"
#include "daemon/scenario.hpp"

namespace ambd::sim {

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
  /// When the window asks for it (ReportWindow::step_response).
  std::optional<StepResponseSpec> step_spec;
  control::StepResponseFigures step;
};

struct Event {
  double t_s = 0.0;
  std::string type;
  nlohmann::json detail = nlohmann::json::object();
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
  std::vector<std::string> signal_names;
  std::vector<WindowResult> windows;
  std::vector<Event> events;
};

/// Runs the whole scenario. Never throws for a diverging run: it stops and reports !ok.
SimulationResult run_scenario(Scenario& scenario);

/// The report as JSON (schema in docs/scenario.md).
nlohmann::json to_json(const SimulationResult& result);

/// A short human-readable summary for the terminal.
std::string summary_text(const SimulationResult& result);

}  // namespace ambd::sim
