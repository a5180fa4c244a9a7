#pragma once
// Loop figures of a scenario's plant and controller, axis by axis, as `ambd analyze` prints
// them and as the controller files record them.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/design/frequency_response.hpp"
#include "control/design/loop_analysis.hpp"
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
/// The same for any plant and controller (where: the file named in errors).
std::vector<AxisLoopFigures> analyze_loops(const plant::Plant& plant,
                                           const control::Controller& controller, double ts_s,
                                           int delay_samples, double speed_hz,
                                           const std::string& where);
/// The sampled loops themselves, axis by axis (the controller must outlive them).
std::vector<control::SampledAxisLoop> sampled_axis_loops(const plant::Plant& plant,
                                                         const control::Controller& controller,
                                                         double ts_s, int delay_samples,
                                                         double speed_hz, const std::string& where);

/// {"crossover_hz", "phase_margin_deg", "peak_sensitivity_db", "iso_14839_3_zone", ...}.
nlohmann::json to_json(const control::LoopFigures& figures);

/// A table for the terminal.
std::string loop_figures_text(const std::vector<AxisLoopFigures>& loops);

}  // namespace ambd::daemon
