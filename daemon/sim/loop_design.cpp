#include "daemon/sim/loop_design.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "control/design/loop_analysis.hpp"
#include "control/dsp/iso14839.hpp"
#include "control/dsp/state_space.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/plant_factory.hpp"

namespace ambd::daemon {

std::vector<control::SampledAxisLoop> sampled_axis_loops(const plant::Plant& plant,
                                                         const control::Controller& controller,
                                                         double ts_s, int delay_samples,
                                                         double speed_hz,
                                                         const std::string& where) {
  const plant::Linearisable* lin = linearisable(plant);
  const auto* ctrl = dynamic_cast<const control::LinearisableController*>(&controller);
  if (lin == nullptr) throw config::ConfigError(where + ": this plant has no linearisation");
  if (ctrl == nullptr) {
    throw config::ConfigError(where + ": this controller has no frequency response");
  }
  const plant::LinearModel model = lin->linearised(speed_hz);
  // Per-axis figures are meaningful only where each current drives its own axis alone.
  control::StateSpace plant_ss{model.a, model.b, model.c, model.d, 0.0};
  const Eigen::MatrixXcd g = control::frequency_response(plant_ss, 2.0 * std::numbers::pi * 100.0);
  for (Eigen::Index i = 0; i < g.rows(); ++i) {
    for (Eigen::Index j = 0; j < g.cols(); ++j) {
      if (i != j && std::abs(g(i, j)) > 1e-9 * std::abs(g(i, i))) {
        throw config::ConfigError(where +
                                  ": the plant's axes are coupled (current of one axis moves "
                                  "another), so single-axis loop figures are not defined");
      }
    }
  }
  std::vector<control::SampledAxisLoop> out;
  for (std::size_t a = 0; a < plant.axes(); ++a) {
    out.emplace_back(
        model, a, [ctrl, a](double w) { return ctrl->axis_response(a, w); }, ts_s, delay_samples);
  }
  return out;
}

std::vector<AxisLoopFigures> analyze_loops(const plant::Plant& plant,
                                           const control::Controller& controller, double ts_s,
                                           int delay_samples, double speed_hz,
                                           const std::string& where) {
  const auto loops = sampled_axis_loops(plant, controller, ts_s, delay_samples, speed_hz, where);
  std::vector<AxisLoopFigures> out;
  for (std::size_t a = 0; a < loops.size(); ++a) {
    out.push_back({plant.axis_names()[a], control::sampled_loop_figures(loops[a], ts_s)});
  }
  return out;
}

std::vector<AxisLoopFigures> analyze_loops(const sim::Scenario& s, double speed_hz) {
  return analyze_loops(*s.plant, *s.controller, s.control_period_s(), s.computation_delay_samples,
                       speed_hz, s.path);
}

nlohmann::json to_json(const control::LoopFigures& f) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json j;
  j["crossover_hz"] = num(f.crossover_hz);
  j["phase_margin_deg"] = num(f.phase_margin_deg);
  j["peak_sensitivity_db"] = num(f.peak_sensitivity_db);
  j["peak_sensitivity_hz"] = num(f.peak_sensitivity_hz);
  j["iso_14839_3_zone"] = std::string(control::to_string(f.sensitivity_zone));
  j["lower_gain_margin_db"] = f.lower_gain_margin ? num(f.lower_gain_margin->db) : nlohmann::json();
  j["upper_gain_margin_db"] = f.upper_gain_margin ? num(f.upper_gain_margin->db) : nlohmann::json();
  return j;
}

std::string loop_figures_text(const std::vector<AxisLoopFigures>& loops) {
  std::string out =
      "axis  crossover [Hz]  phase margin [deg]  peak |S| [dB] at [Hz]  ISO 14839-3  gain "
      "margins [dB]\n";
  char line[256];
  for (const auto& l : loops) {
    const auto& f = l.figures;
    std::snprintf(line, sizeof line, "%-5s %14.1f %19.1f %14.2f %7.0f %12s %8.1f / %+.1f\n",
                  l.axis.c_str(), f.crossover_hz, f.phase_margin_deg, f.peak_sensitivity_db,
                  f.peak_sensitivity_hz,
                  std::string(control::to_string(f.sensitivity_zone)).c_str(),
                  f.lower_gain_margin ? f.lower_gain_margin->db : NAN,
                  f.upper_gain_margin ? f.upper_gain_margin->db : NAN);
    out += line;
  }
  return out;
}

}  // namespace ambd::daemon
