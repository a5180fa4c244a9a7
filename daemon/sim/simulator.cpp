#include "daemon/sim/simulator.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "control/controllers/compensation_control.hpp"
#include "control/controllers/stiffness_identification_control.hpp"
#include "control/dsp/decibel.hpp"
#include "control/dsp/signal_stats.hpp"
#include "control/dsp/spectrum.hpp"
#include "daemon/config/runout_table_json.hpp"
#include "daemon/sim/build_version.hpp"
#include "daemon/sim/report_windows.hpp"
#include "daemon/sim/supervised_run.hpp"
#include "supervisor/reference_ramp.hpp"

namespace ambd::sim {
namespace {

using control::AxisArray;

// The position reference the scenario's commands ask for: the levitation/landing ramp between
// two positions (the supervisor's own ReferenceRamp), a static part per axis held at both of
// its ends, and an optional sine per axis on top.
class ReferenceGenerator {
 public:
  void start_ramp(const AxisArray& from, const AxisArray& to, double t0_s, double ramp_s) {
    ramp_.start(from, to, t0_s, ramp_s);
  }
  [[nodiscard]] bool ramp_done(double t_s) const { return ramp_.done(t_s); }
  void set_static(std::size_t axis, double value_m) { ramp_.hold_axis(axis, value_m); }
  void set_sine(std::size_t axis, double amplitude_m, double frequency_hz, double t0_s) {
    sine_amplitude_m_[axis] = amplitude_m;
    sine_frequency_hz_[axis] = frequency_hz;
    sine_t0_s_[axis] = t0_s;
  }
  [[nodiscard]] AxisArray at(double t_s) const {
    AxisArray r = ramp_.at(t_s);
    for (std::size_t a = 0; a < r.size(); ++a) {
      if (sine_amplitude_m_[a] != 0.0) {
        r[a] += sine_amplitude_m_[a] *
                std::sin(2.0 * std::numbers::pi * sine_frequency_hz_[a] * (t_s - sine_t0_s_[a]));
      }
    }
    return r;
  }

 private:
  supervisor::ReferenceRamp ramp_;
  AxisArray sine_amplitude_m_{}, sine_frequency_hz_{}, sine_t0_s_{};
};

bool all_finite(const AxisArray& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

nlohmann::json status_json(const control::CompensationStatus& st) {
  return {{"compensating", st.compensating}, {"suspended", st.suspended},
          {"calibrating", st.calibrating},   {"runout_valid", st.runout_valid},
          {"diverged", st.diverged},         {"fell_back", st.fell_back}};
}

nlohmann::json identification_json(const control::StiffnessIdentificationStatus& st,
                                   const plant::Plant& plant) {
  nlohmann::json axes = nlohmann::json::array();
  for (std::size_t a = 0; a < st.axes; ++a) {
    const control::StiffnessEstimate& e = st.estimates[a];
    axes.push_back({{"axis", plant.axis_names()[a]},
                    {"valid", e.valid},
                    {"adopted", st.adopted[a]},
                    {"rotor_harmonic_overlap", e.rotor_harmonic_overlap},
                    {"k_x_N_m", e.k_x_N_m},
                    {"k_i_N_A", e.k_i_N_A},
                    {"phase_residual_deg", e.phase_residual_rad * 180.0 / std::numbers::pi},
                    {"min_displacement_m", e.min_displacement_m}});
  }
  nlohmann::json f = nlohmann::json::array();
  for (std::size_t j = 0; j < st.frequency_count; ++j) f.push_back(st.frequencies_hz[j]);
  return {{"frequencies_hz", f}, {"axes", axes}};
}

}  // namespace

SimulationResult run_scenario(Scenario& s) {
  if (s.supervised) return run_supervised(s);
  SimulationResult res;
  res.scenario = s.name;
  res.control_rate_hz = s.control_rate_hz;
  const auto wall_start = std::chrono::steady_clock::now();

  plant::Plant& plant = *s.plant;
  control::Controller& controller = *s.controller;
  const std::size_t axes = plant.axes();
  const double Ts = s.control_period_s();
  const long steps = std::lround(s.duration_s * s.control_rate_hz);

  // Signal layout: sensed displacement, current reference, then the plant's truth signals.
  for (const auto& a : plant.axis_names()) res.signal_names.push_back(a);
  for (const auto& a : plant.axis_names()) res.signal_names.push_back("i_ref_" + a);
  const std::size_t plant_first = res.signal_names.size();
  for (const auto& n : plant.signal_names()) res.signal_names.push_back(n);
  std::vector<double> row(res.signal_names.size(), 0.0);

  WindowRecorders recorders(s, steps, row.size());

  ReferenceGenerator reference;
  bool coils_on = false;
  bool landing = false;
  AxisArray levitation_start{};
  // Computation delay: the command computed from sample k reaches the amplifier delay periods
  // later. A ring of delay slots: slot k % delay holds the command of period k - delay.
  std::vector<AxisArray> delay_line(static_cast<std::size_t>(s.computation_delay_samples),
                                    AxisArray{});
  std::size_t next_command = 0;
  int touchdowns_seen = plant.touchdowns();
  // Harmonic compensation commands and state changes (null for a plain PID).
  auto* compensation = dynamic_cast<control::CompensationControl*>(&controller);
  control::CompensationStatus status_seen{};
  if (compensation != nullptr) status_seen = compensation->compensation_status();
  double calibration_end_s = -1.0;
  auto* identification = dynamic_cast<control::StiffnessIdentificationControl*>(&controller);
  std::uint64_t identifications_seen =
      identification != nullptr ? identification->stiffness_identification_status().completed : 0;
  res.final_state = "idle";

  long k = 0;
  for (; k < steps; ++k) {
    const double t = static_cast<double>(k) * Ts;
    plant.set_speed_hz(s.speed_hz_at(t));
    const control::Measurement m = plant.sample();
    bool escaped = false;
    for (std::size_t a = 0; a < axes; ++a) {
      escaped = escaped || !(std::abs(m.displacement_m[a]) < kDivergedDisplacement_m);
    }
    if (escaped) {
      res.ok = false;
      res.reason = "rotor displacement beyond 10 mm at t = " + std::to_string(t) + " s";
      break;
    }

    while (next_command < s.commands.size() && s.commands[next_command].t_s <= t + 0.5 * Ts) {
      const config::TimedCommand& c = s.commands[next_command++];
      Event e{t, "command", {{"command", c.name}}};
      switch (c.kind) {
        case config::CommandKind::kLevitate:
          if (!coils_on) {
            controller.reset();
            levitation_start = m.displacement_m;
            coils_on = true;
          }
          landing = false;
          reference.start_ramp(m.displacement_m, AxisArray{}, t, c.ramp_s);
          break;
        case config::CommandKind::kLand:
          if (coils_on) {
            reference.start_ramp(reference.at(t), levitation_start, t, c.ramp_s);
            landing = true;
          }
          break;
        case config::CommandKind::kReference:
          reference.set_static(c.axis, c.value_m);
          e.detail["axis"] = plant.axis_names()[c.axis];
          e.detail["value_m"] = c.value_m;
          break;
        case config::CommandKind::kReferenceSine:
          reference.set_sine(c.axis, c.amplitude_m, c.frequency_hz, t);
          e.detail["axis"] = plant.axis_names()[c.axis];
          e.detail["amplitude_m"] = c.amplitude_m;
          e.detail["frequency_hz"] = c.frequency_hz;
          break;
        // The loader only accepts these with a CompensationControl.
        case config::CommandKind::kEnableCompensation:
          e.detail["accepted"] = compensation->enable_compensation();
          break;
        case config::CommandKind::kDisableCompensation:
          compensation->disable_compensation();
          break;
        case config::CommandKind::kCalibrateRunout:
          e.detail["duration_s"] = c.duration_s;
          e.detail["accepted"] = compensation->start_runout_calibration();
          if (e.detail["accepted"].get<bool>()) calibration_end_s = t + c.duration_s;
          break;
        case config::CommandKind::kSetNotchTheta: {
          bool accepted = true;
          if (c.theta_rad) {
            e.detail["theta_deg"] = *c.theta_rad * 180.0 / std::numbers::pi;
            accepted = compensation->set_notch_theta(*c.theta_rad);
          }
          if (c.conical_theta_rad) {
            e.detail["conical_theta_deg"] = *c.conical_theta_rad * 180.0 / std::numbers::pi;
            accepted = compensation->set_conical_notch_theta(*c.conical_theta_rad) && accepted;
          }
          e.detail["accepted"] = accepted;
        } break;
        case config::CommandKind::kIdentifyStiffness:  // the loader checked the controller
          e.detail["accepted"] = identification->start_stiffness_identification(c.identification);
          break;
        case config::CommandKind::kSetSpeed:  // the loader only accepts these with a supervisor
        case config::CommandKind::kReset:
        case config::CommandKind::kSetParams:
        case config::CommandKind::kMeasureSensitivity:
          break;
      }
      res.events.push_back(std::move(e));
    }
    if (calibration_end_s >= 0.0 && t + 0.5 * Ts >= calibration_end_s) {
      calibration_end_s = -1.0;
      const bool settled = compensation->finish_runout_calibration();
      Event e{t,
              settled ? "runout_calibrated" : "runout_calibration_unsettled",
              {{"revolution_change", compensation->runout_calibration_change()}}};
      if (settled) {
        e.detail["table"] =
            config::runout_table_json(compensation->runout_table(), plant.axis_names());
      }
      res.events.push_back(std::move(e));
    }
    if (landing && reference.ramp_done(t)) {
      coils_on = false;
      landing = false;
      res.events.push_back({t, "coils_off", {}});
    }

    const AxisArray ref = reference.at(t);
    AxisArray command{};
    if (coils_on) controller.step(m, ref, command);
    if (identification != nullptr &&
        identification->stiffness_identification_status().completed != identifications_seen) {
      const control::StiffnessIdentificationStatus& st =
          identification->stiffness_identification_status();
      identifications_seen = st.completed;
      res.events.push_back({t, "stiffness_identified", identification_json(st, plant)});
    }
    if (compensation != nullptr) {
      const control::CompensationStatus st = compensation->compensation_status();
      if (!(st == status_seen)) {
        const char* type = st.fell_back && !status_seen.fell_back ? "fallback_to_pid"
                           : st.diverged && !status_seen.diverged ? "notch_diverged"
                                                                  : "compensation_status";
        res.events.push_back({t, type, status_json(st)});
        status_seen = st;
      }
    }
    if (!all_finite(command)) {
      res.ok = false;
      res.reason =
          "controller produced a non-finite current reference at t = " + std::to_string(t) + " s";
      break;
    }
    AxisArray applied = command;
    if (!delay_line.empty()) {
      AxisArray& slot = delay_line[static_cast<std::size_t>(k) % delay_line.size()];
      applied = slot;
      slot = command;
    }

    if (recorders.wanted(k)) {
      for (std::size_t a = 0; a < axes; ++a) {
        row[a] = m.displacement_m[a];
        row[axes + a] = command[a];
      }
      plant.signals(std::span<double>(row).subspan(plant_first));
      recorders.record(k, row, s.speed_hz_at(t));
    }

    plant.step(Ts, applied);
    if (!plant.finite()) {
      res.ok = false;
      res.reason = "plant state became non-finite at t = " + std::to_string(t) + " s";
      break;
    }
    if (plant.touchdowns() != touchdowns_seen) {
      touchdowns_seen = plant.touchdowns();
      res.events.push_back({t + Ts, "touchdown", {{"count", touchdowns_seen}}});
    }
  }
  res.sim_time_s = static_cast<double>(k) * Ts;
  res.touchdowns = plant.touchdowns();
  res.touchdown_rings = touchdown_report(plant);
  res.final_state = !res.ok ? "failed" : (coils_on ? "levitated" : "idle");
  if (!res.ok) res.events.push_back({res.sim_time_s, "diverged", {{"reason", res.reason}}});

  res.windows = recorders.results(s, res.signal_names);
  res.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return res;
}

nlohmann::json to_json(const SimulationResult& r) {
  using nlohmann::json;
  json j;
  j["ambd_version"] = build_version();
  j["scenario"] = r.scenario;
  j["ok"] = r.ok;
  if (!r.ok) j["reason"] = r.reason;
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["realtime_factor"] = r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0;
  j["control_rate_hz"] = r.control_rate_hz;
  j["final_state"] = r.final_state;
  j["touchdowns"] = r.touchdowns;
  j["touchdown_rings"] = json::array();
  for (const RingReport& ring : r.touchdown_rings) j["touchdown_rings"].push_back(to_json(ring));
  j["signals"] = r.signal_names;
  json windows = json::object();
  auto finite_or_null = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  for (const auto& w : r.windows) {
    json jw;
    jw["from_s"] = w.from_s;
    jw["to_s"] = w.to_s;
    jw["rotor_hz"] = w.rotor_hz;
    json h = json::object();
    for (const auto& [sig, per_order] : w.harmonics_db) {
      json o = json::object();
      for (const auto& [order, v] : per_order) o[std::to_string(order)] = finite_or_null(v);
      h[sig] = o;
    }
    jw["harmonics_db"] = h;
    auto per_signal = [&](const std::map<std::string, double>& values) {
      json o = json::object();
      for (const auto& [sig, v] : values) o[sig] = finite_or_null(v);
      return o;
    };
    jw["peak"] = per_signal(w.peak);
    jw["rms"] = per_signal(w.rms);
    jw["mean"] = per_signal(w.mean);
    jw["min"] = per_signal(w.min);
    jw["max"] = per_signal(w.max);
    jw["max_step"] = per_signal(w.max_step);
    if (w.step_spec) {
      const control::StepResponseFigures& f = w.step;
      jw["step_response"] = {{"signal", w.step_spec->signal},
                             {"target", w.step_spec->target},
                             {"band", w.step_spec->band},
                             {"initial", finite_or_null(f.initial)},
                             {"final", finite_or_null(f.final)},
                             {"peak", finite_or_null(f.peak)},
                             {"overshoot", finite_or_null(f.overshoot)},
                             {"rise_time_s", finite_or_null(f.rise_time_s)},
                             {"settling_time_s", finite_or_null(f.settling_time_s)},
                             {"steady_state_error", finite_or_null(f.steady_state_error)}};
    }
    windows[w.name] = jw;
  }
  j["windows"] = windows;
  json events = json::array();
  for (const auto& e : r.events) {
    json je = e.detail;
    je["t_s"] = e.t_s;
    je["type"] = e.type;
    events.push_back(je);
  }
  j["events"] = events;
  if (r.supervised) j["supervised"] = supervised_json(*r.supervised);
  if (!r.measurements.is_null()) j["measurements"] = r.measurements;
  return j;
}

std::string summary_text(const SimulationResult& r) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "scenario   %s\n", r.scenario.c_str());
  out += line;
  std::snprintf(line, sizeof line, "result     %s%s%s\n", r.ok ? "ok" : "FAILED", r.ok ? "" : ": ",
                r.reason.c_str());
  out += line;
  std::snprintf(line, sizeof line,
                "simulated  %.3f s at %.0f Hz in %.3f s wall (%.0fx real time)\n", r.sim_time_s,
                r.control_rate_hz, r.wall_time_s,
                r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0);
  out += line;
  std::snprintf(line, sizeof line, "final      %s, %d touchdown contact(s)\n",
                r.final_state.c_str(), r.touchdowns);
  out += line;
  out += summary_text(r.touchdown_rings);
  for (const auto& w : r.windows) {
    std::snprintf(line, sizeof line, "\nwindow \"%s\" %.3f-%.3f s, rotor %.1f Hz\n", w.name.c_str(),
                  w.from_s, w.to_s, w.rotor_hz);
    out += line;
    std::string header = "  signal            peak        rms";
    for (int o : w.orders) {
      std::snprintf(line, sizeof line, "   %2dx [dB]", o);
      header += line;
    }
    out += header + "\n";
    for (const auto& name : r.signal_names) {
      // The summary shows the signals an operator reads first; the JSON has all of them.
      const bool shown = name.rfind("i_ref_", 0) != 0 && name.find("contact") == std::string::npos;
      if (!shown) continue;
      std::snprintf(line, sizeof line, "  %-14s %10.3g %10.3g", name.c_str(), w.peak.at(name),
                    w.rms.at(name));
      out += line;
      if (auto it = w.harmonics_db.find(name); it != w.harmonics_db.end()) {
        for (int o : w.orders) {
          std::snprintf(line, sizeof line, " %10.1f", it->second.at(o));
          out += line;
        }
      }
      out += "\n";
    }
  }
  return out;
}

}  // namespace ambd::sim
