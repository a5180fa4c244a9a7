#include "daemon/sim/harmonic_analysis.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "control/controllers/compound_controller.hpp"
#include "control/design/format_text.hpp"
#include "control/design/modal_reduction.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/plant_factory.hpp"

namespace ambd::daemon {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

std::string rc_line(const char* what, const control::RcCondition& c, double gain) {
  return control::format_text(
      "  %-34s gamma %6.1f .. %6.1f deg  (31) %-4s margin %6.1f deg at %7.0f rad/s\n"
      "  %-34s max|X| %7.2f  min|cos| %.3f  bound (32) %.5f  pointwise %.5f  small-gain %.5f "
      "A/A (K_rc %.5f = %.0f %% of the small-gain bound)\n",
      what, c.gamma_min_deg, c.gamma_max_deg, c.phase_ok ? "ok" : "FAIL", c.phase_margin_deg,
      c.worst_phase_rad_s, "", c.max_x, c.min_abs_cos, c.bound_paper, c.bound_pointwise,
      c.bound_small_gain, gain, 100.0 * gain / c.bound_small_gain);
}

nlohmann::json pair_deg(double a, double b) {
  auto r = [](double v) { return std::round(v * 100.0) / 100.0; };
  return nlohmann::json::array({r(a), r(b)});
}

}  // namespace

HarmonicModel harmonic_model(const sim::Scenario& s) {
  HarmonicModel m = harmonic_model(*s.plant, *s.controller, s.computation_delay_samples,
                                   s.control_period_s(), s.path);
  m.scenario = s.name;
  return m;
}

namespace {

// The conditions of one plane channel (or one rotor mode: what names it).
std::string margins_text(const std::string& what, const control::PlantAtSpeed& plant_at,
                         const control::HarmonicDesign& d, const std::vector<double>& speeds,
                         const control::HarmonicModelOptions& options) {
  using namespace control;
  std::string out = control::format_text(
      "paper A stability conditions of %s (K_rc %.5f A/A, N1 %.2f, a_f %.4f, 1x tooth %.4f, "
      "eps %.1f rad/s, theta %.1f deg)\n",
      what.c_str(), d.rc_params.gain_A_per_A, d.rc_params.lead_samples, d.rc_params.forgetting,
      d.rc_tooth_1x, d.eps_rad_s, d.theta_rad * kDeg);
  if (d.rc) {
    RcConditionOptions paper;
    paper.reading = LoopReading::kContinuous;
    paper.with_q = false;
    out += "repetitive loop (31)/(32):\n";
    out += rc_line("continuous, no Q, w <= 1e4 (paper)",
                   evaluate_rc_condition(plant_at(0.0), d, paper), d.rc_params.gain_A_per_A);
    for (double f : speeds) {
      RcConditionOptions sampled;
      sampled.speed_hz = f;
      const std::string line = control::format_text("sampled, Q, to Nyquist, %.0f Hz", f);
      out += rc_line(line.c_str(), evaluate_rc_condition(plant_at(f), d, sampled),
                     d.rc_params.gain_A_per_A);
    }
    RcConditionOptions lead;
    lead.speed_hz = speeds.empty() ? 200.0 : speeds.front();
    out += "  N1 satisfying (31), sampled:";
    for (const LeadInterval& i : rc_lead_range(plant_at(lead.speed_hz), d, lead, 0.0, 10.0, 0.05)) {
      out += control::format_text(" [%.2f, %.2f]", i.from_samples, i.to_samples);
    }
    paper.speed_hz = 0.0;
    out += "; continuous (paper):";
    for (const LeadInterval& i : rc_lead_range(plant_at(0.0), d, paper, 0.0, 10.0, 0.05)) {
      out += control::format_text(" [%.2f, %.2f]", i.from_samples, i.to_samples);
    }
    out += "\n";
  }
  out +=
      "speed [Hz]  N/rev  arg S1 [deg]  (36) margin [deg]  printed (36) [deg]  arg S2 [deg]  (41) "
      "margin [deg]  max|lambda| at theta  K_rc limit (eigenvalues) [A/A]\n";
  for (double f : speeds) {
    const PlaneClosedLoop loop(plant_at(f), d, f, options);
    const NotchCondition n = notch_condition(loop, d.theta_rad);
    const StiffnessCondition s = stiffness_condition(loop);
    const double limit = d.rc ? rc_gain_limit(loop, d.theta_rad, 0.1) : 0.0;
    out += control::format_text("%10.1f %6.1f %13.1f %18.1f %19.1f %13.1f %14.1f%s %17.9f %13.5f\n",
                                f, loop.samples_per_revolution(), n.arg_s1_deg, n.margin_deg,
                                n.paper_printed_margin_deg, s.arg_s2_deg, s.margin_deg,
                                s.applicable ? "" : "*", loop.spectral_radius(d.theta_rad), limit);
  }
  return out;
}

}  // namespace

std::string harmonic_margins_text(const HarmonicModel& m, const std::vector<double>& speeds,
                                  const control::HarmonicModelOptions& options) {
  std::string out;
  if (!m.modal()) {
    const control::SampledAxisPlant& plant = m.plant;
    out = margins_text(
        m.scenario, [&plant](double) { return plant; }, m.design, speeds, options);
  }
  for (const HarmonicMode& mode : m.modes) {
    const double mix = mode.design.gcm_params.k_x_N_m / m.modes.front().design.gcm_params.k_x_N_m;
    out += control::format_text(
        "%s mode: (A %s B) / 2 of the sensor planes, G_cm bearing mix %.4f of the "
        "translational one\n",
        mode.name.c_str(), mode.key_prefix.empty() ? "+" : "-", mix);
    out += margins_text(m.scenario + ", " + mode.name + " mode", mode.plant_at, mode.design, speeds,
                        options);
  }
  out += "(* (41) is the resonant G_cm's condition; this design's G_cm is direct)\n";
  return out;
}

std::string theta_table_text(const std::vector<control::ThetaStability>& table) {
  std::string out =
      "speed [Hz]  N/rev  RC modes  stable theta (eigenvalues) [deg]           (36) "
      "first-order [deg]  theta [deg]  margin [deg]  max|lambda|\n";
  for (const auto& t : table) {
    std::string iv;
    for (const auto& i : t.stable) {
      iv += control::format_text("[%.1f, %.1f] ", i.from_deg, control::wrap_deg(i.to_deg));
    }
    if (iv.empty()) iv = "none";
    out += control::format_text("%10.1f %6.1f %5d%s  %-44s [%.1f, %.1f] %14.1f %12.1f %14.9f\n",
                                t.speed_hz, t.samples_per_revolution, t.rc_harmonics,
                                t.rc_complete ? " " : "*", iv.c_str(), t.first_order.from_deg,
                                control::wrap_deg(t.first_order.to_deg), t.theta_deg, t.margin_deg,
                                t.spectral_radius);
  }
  out += "(* the RC memory model truncated to its lowest harmonics at this speed)\n";
  return out;
}

namespace {

// One mode's keys of a schedule point, the interval around the (unwrapped) theta.
void add_point_keys(nlohmann::json& p, const std::string& prefix,
                    const control::ThetaStability& t) {
  const auto widest =
      std::max_element(t.stable.begin(), t.stable.end(),
                       [](const auto& a, const auto& b) { return a.width_deg() < b.width_deg(); });
  const double shift = t.theta_deg - widest->centre_deg();
  const double turns = std::round(shift / 360.0) * 360.0;
  p[prefix + "theta_deg"] = std::round(t.theta_deg * 100.0) / 100.0;
  p[prefix + "margin_deg"] = std::round(t.margin_deg * 100.0) / 100.0;
  p[prefix + "stable_deg"] = pair_deg(widest->from_deg + turns, widest->to_deg + turns);
  const double fo_turns = std::round((t.theta_deg - t.first_order.centre_deg()) / 360.0) * 360.0;
  p[prefix + "first_order_deg"] =
      pair_deg(t.first_order.from_deg + fo_turns, t.first_order.to_deg + fo_turns);
}

nlohmann::json schedule_points(const std::string& scenario,
                               const std::vector<std::string>& prefixes,
                               const std::vector<std::vector<control::ThetaStability>>& tables) {
  nlohmann::json points = nlohmann::json::array();
  bool ended = false;
  for (std::size_t k = 0; k < tables.front().size(); ++k) {
    bool found = true;
    for (const auto& table : tables) found = found && table.at(k).found;
    const double speed_hz = tables.front()[k].speed_hz;
    if (!found) {
      if (!points.empty()) ended = true;
      continue;
    }
    if (ended) {
      throw config::ConfigError(
          control::format_text("%s: no stable theta between two stable speeds (below "
                               "%.1f Hz): a schedule cannot express the gap",
                               scenario.c_str(), speed_hz));
    }
    nlohmann::json p;
    p["speed_hz"] = speed_hz;
    for (std::size_t m = 0; m < tables.size(); ++m) add_point_keys(p, prefixes[m], tables[m][k]);
    points.push_back(p);
  }
  if (points.size() < 2) {
    throw config::ConfigError(scenario + ": fewer than two speeds with a stable theta");
  }
  return points;
}

}  // namespace

nlohmann::json theta_schedule_json(const HarmonicModel& m,
                                   const std::vector<control::ThetaStability>& table,
                                   const std::string& command) {
  nlohmann::json j;
  j["description"] =
      "Notch phase schedule for " + m.scenario +
      "'s compound controller (PID + RC + notch + G_cm as configured), adaptive_notch.hpp "
      "convention: at each speed the interval of theta where every eigenvalue of the sampled "
      "closed loop of one bearing plane is inside the unit circle (stable_deg, the widest one), "
      "theta its centre, margin_deg its half width, first_order_deg condition (36)'s interval "
      "|arg S1 + theta| < 90 deg beside it (docs/stability.md).";
  j["source"] = "generated by `" + command + "` (control/design/harmonic_stability.hpp)";
  j["points"] = schedule_points(m.scenario, {""}, {table});
  return j;
}

nlohmann::json theta_schedule_json(const HarmonicModel& m,
                                   const std::vector<std::vector<control::ThetaStability>>& tables,
                                   const std::string& command) {
  if (tables.size() != m.modes.size() || tables.empty()) {
    throw std::invalid_argument("theta_schedule_json: one table per mode");
  }
  for (const auto& t : tables) {
    if (t.size() != tables.front().size()) {
      throw std::invalid_argument("theta_schedule_json: the modes' tables differ in length");
    }
  }
  std::vector<std::string> prefixes;
  for (const HarmonicMode& mode : m.modes) prefixes.push_back(mode.key_prefix);
  nlohmann::json j;
  j["description"] =
      "Modal notch phase schedule for " + m.scenario +
      "'s compound controller (PID + RC + modal notch + G_cm as configured, two bearing planes), "
      "adaptive_notch.hpp convention: at each speed, per rotor mode, the interval of the mode's "
      "notch phase where every eigenvalue of the sampled closed loop of the mode (translational "
      "(A + B) / 2: theta_deg, margin_deg, stable_deg, first_order_deg; conical (A - B) / 2, "
      "gyroscopically coupled: the conical_ keys, the same meaning) is inside the unit circle "
      "(stable_deg, the widest one), theta its centre, margin_deg its half width, first_order_deg "
      "condition (36)'s interval |arg S1 + theta| < 90 deg beside it (docs/stability.md).";
  j["source"] = "generated by `" + command +
                "` (control/design/harmonic_stability.hpp, control/design/modal_reduction.hpp)";
  j["points"] = schedule_points(m.scenario, prefixes, tables);
  return j;
}

std::string theta_schedule_file_text(const nlohmann::json& j) {
  std::string out = "{\n  \"description\": " + j.at("description").dump() +
                    ",\n  \"source\": " + j.at("source").dump() + ",\n  \"points\": [\n";
  const auto& points = j.at("points");
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto& p = points[k];
    out += "    {\"speed_hz\": " + p.at("speed_hz").dump();
    for (const char* prefix : {"", "conical_"}) {
      if (!p.contains(std::string(prefix) + "theta_deg")) continue;
      for (const char* key : {"theta_deg", "margin_deg", "stable_deg", "first_order_deg"}) {
        const std::string name = std::string(prefix) + key;
        out += ", \"" + name + "\": " + p.at(name).dump();
      }
    }
    out += std::string("}") + (k + 1 < points.size() ? ",\n" : "\n");
  }
  return out + "  ]\n}\n";
}

}  // namespace ambd::daemon
