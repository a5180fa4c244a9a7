#pragma once
// Loop figures of a scenario's plant and controller, axis by axis, as `ambd analyze` prints
// them and as the controller files record them.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/design/frequency_response.hpp"
#include "daemon/sim/scenario.hpp"

namespace ambd::daemon {

struct AxisLoopFigures {
  std::string axis;
  control::LoopFigures figures;
};

/// The sampled loop of every axis (ZOH plant linearised at speed_hz, the scenario's
/// computation delay, the discrete controller law). Throws config::ConfigError if the plant
/// cannot be linearised, the controller is not linear, or the axes are coupled (model C).
std::vector<AxisLoopFigures> analyze_loops(const sim::Scenario& scenario, double speed_hz);

/// {"crossover_hz", "phase_margin_deg", "peak_sensitivity_db", "iso_14839_3_zone", ...}.
nlohmann::json to_json(const control::LoopFigures& figures);

/// A table for the terminal.
std::string loop_figures_text(const std::vector<AxisLoopFigures>& loops);

}  // namespace ambd::daemon
