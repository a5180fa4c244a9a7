#include "daemon/sim/sensitivity_measurement.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include "control/design/measured_response.hpp"
#include "control/dsp/decibel.hpp"
#include "control/dsp/iso14839.hpp"
#include "daemon/sim/loop_design.hpp"

namespace ambd::sim {
namespace {

using Record = daemon::ExcitationRecord;
using nlohmann::json;

// A point's responses are compared with the model where its coherence is at least this
// (docs/commissioning.md): below it, noise spreads the blocks and the point says less.
constexpr double kCoherent = 0.999;

double deg(std::complex<double> v) {
  return std::arg(v) * 180.0 / std::numbers::pi;
}
json num(double v) {
  return std::isfinite(v) ? json(v) : json();
}

struct Peak {
  double db = -INFINITY;
  double hz = 0.0;
  double grid_db = -INFINITY;
};

// The largest |S| of the grid, refined by the parabola through it and its neighbours in
// (log f, dB): the grid steps are 12 % apart at 20 points per decade, and a broad peak's top
// is a parabola there.
Peak peak_of(const std::vector<control::MeasuredResponse>& r) {
  Peak p;
  std::size_t best = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double v = control::db(std::abs(r[k].sensitivity));
    if (v > p.grid_db) {
      p.grid_db = v;
      best = k;
    }
  }
  if (r.empty()) return p;
  p.db = p.grid_db;
  p.hz = r[best].frequency_hz;
  if (best == 0 || best + 1 >= r.size()) return p;
  const double x0 = std::log(r[best - 1].frequency_hz);
  const double x1 = std::log(r[best].frequency_hz);
  const double x2 = std::log(r[best + 1].frequency_hz);
  const double y0 = control::db(std::abs(r[best - 1].sensitivity));
  const double y2 = control::db(std::abs(r[best + 1].sensitivity));
  const double y1 = p.grid_db;
  // Lagrange parabola through the three points; its vertex.
  const double d0 = (y0 - y1) / (x0 - x1);
  const double d2 = (y2 - y1) / (x2 - x1);
  const double a = (d2 - d0) / (x2 - x0);
  if (!(a < 0.0)) return p;
  const double b = d0 - a * (x0 - x1);  // slope at x1
  const double dx = std::clamp(-b / (2.0 * a), x0 - x1, x2 - x1);
  p.db = y1 + b * dx + a * dx * dx;
  p.hz = std::exp(x1 + dx);
  return p;
}

// The highest frequency where the measured |L| falls through 1, and the phase margin there
// (log-linear between the two points around it).
void crossover_of(const std::vector<control::MeasuredResponse>& r, json& out) {
  out["measured_crossover_hz"] = json();
  out["measured_phase_margin_deg"] = json();
  for (std::size_t k = r.size(); k-- > 1;) {
    const double a = std::abs(r[k - 1].open_loop);
    const double b = std::abs(r[k].open_loop);
    if (!(a >= 1.0 && b < 1.0)) continue;
    const double u = std::log(a) / (std::log(a) - std::log(b));
    const double f = std::exp(std::log(r[k - 1].frequency_hz) +
                              u * (std::log(r[k].frequency_hz) - std::log(r[k - 1].frequency_hz)));
    const double ph0 = deg(r[k - 1].open_loop);
    const double dph = deg(r[k].open_loop / r[k - 1].open_loop);
    double pm = 180.0 + ph0 + u * dph;
    pm = std::remainder(pm, 360.0);
    out["measured_crossover_hz"] = f;
    out["measured_phase_margin_deg"] = pm;
    return;
  }
}

// A run's status after a record of this type, and its event's name after "excitation_".
std::string status_of(Record::Type type) {
  switch (type) {
    case Record::Type::kStarted:
      return "started";
    case Record::Type::kRefused:
      return "refused";
    case Record::Type::kFinished:
      return "finished";
    case Record::Type::kStopped:
      return "stopped";
    case Record::Type::kPoint:
      break;
  }
  return "measuring";
}

}  // namespace

std::vector<double> sensitivity_frequencies_hz(const config::SensitivityRequest& q) {
  const double decades = std::log10(q.to_hz / q.from_hz);
  const auto steps =
      static_cast<std::size_t>(std::max(1.0, std::ceil(decades * q.points_per_decade - 1e-9)));
  std::vector<double> f;
  for (std::size_t k = 0; k <= steps; ++k) {
    f.push_back(q.from_hz *
                std::pow(10.0, decades * static_cast<double>(k) / static_cast<double>(steps)));
  }
  return f;
}

daemon::ExcitationPlan sensitivity_plan(const config::SensitivityRequest& q, std::uint32_t id) {
  daemon::ExcitationPlan p;
  p.id = id;
  p.kind = daemon::ExcitationKind::kSensitivity;
  p.axis_mask = q.axis_mask;
  p.amplitude = q.amplitude_m;
  p.settings = q.settings;
  const std::vector<double> f = sensitivity_frequencies_hz(q);
  p.frequency_count = static_cast<std::uint32_t>(std::min(f.size(), p.frequencies_hz.size()));
  std::copy_n(f.begin(), p.frequency_count, p.frequencies_hz.begin());
  return p;
}

SensitivityMeasurements::SensitivityMeasurements()
    : plans_(std::make_unique<daemon::ExcitationPlanBox>()),
      records_(std::make_unique<daemon::ExcitationRing>()) {}

void SensitivityMeasurements::start(const config::TimedCommand& c, std::uint32_t id, double t_s,
                                    double speed_hz) {
  Run run;
  run.request = c.sensitivity;
  run.id = id;
  run.t_s = t_s;
  run.speed_hz = std::isfinite(speed_hz) ? speed_hz : 0.0;
  runs_.push_back(std::move(run));
  plans_->write(sensitivity_plan(c.sensitivity, id));
}

void SensitivityMeasurements::drain(std::vector<Event>& events) {
  daemon::ExcitationRecord r;
  while (records_->try_pop(r)) {
    const auto run =
        std::find_if(runs_.begin(), runs_.end(), [&r](const Run& x) { return x.id == r.id; });
    if (run == runs_.end()) continue;
    if (r.type == Record::Type::kPoint) {
      run->points.push_back(r);
      continue;
    }
    run->status = status_of(r.type);
    Event e{r.t_s, "excitation_" + run->status, {{"id", r.id}}};
    if (r.type == Record::Type::kStopped) {
      e.detail["state"] = std::string(supervisor::to_string(r.state));
    }
    if (r.why != Record::Why::kNone) {
      run->reason = daemon::to_string(r.why);
      e.detail["reason"] = run->reason;
    }
    if (r.type != Record::Type::kStarted) run->end_t_s = r.t_s;
    events.push_back(std::move(e));
  }
}

json SensitivityMeasurements::report(const Scenario& s) const {
  if (runs_.empty()) return json();
  const plant::Plant& model_plant = *s.model_plant;
  const auto names = model_plant.axis_names();
  json out = json::array();
  for (const Run& run : runs_) {
    const auto loops =
        daemon::sampled_axis_loops(model_plant, *s.controller, s.control_period_s(),
                                   s.computation_delay_samples, run.speed_hz, s.path);
    const auto figures = daemon::analyze_loops(model_plant, *s.controller, s.control_period_s(),
                                               s.computation_delay_samples, run.speed_hz, s.path);
    json j = {{"command", "measure_sensitivity"},
              {"id", run.id},
              {"t_s", run.t_s},
              {"status", run.status},
              {"amplitude_m", run.request.amplitude_m},
              {"from_hz", run.request.from_hz},
              {"to_hz", run.request.to_hz},
              {"points_per_decade", run.request.points_per_decade},
              {"coherence_threshold", kCoherent},
              {"model", "the params file's plant without the scenario's overrides"}};
    if (!run.reason.empty()) j["reason"] = run.reason;
    j["duration_s"] = run.end_t_s >= 0.0 ? json(run.end_t_s - run.t_s) : json();
    json axes = json::object();
    for (std::size_t a = 0; a < names.size(); ++a) {
      if (((run.request.axis_mask >> a) & 1U) == 0) continue;
      std::vector<control::MeasuredResponse> r;
      for (const Record& p : run.points) {
        if (p.axis == a) r.push_back(control::estimate_response(p.correlation, true));
      }
      json ax;
      const control::LoopFigures& mf = figures[a].figures;
      ax["model_peak_sensitivity_db"] = num(mf.peak_sensitivity_db);
      ax["model_peak_sensitivity_hz"] = num(mf.peak_sensitivity_hz);
      ax["model_iso_14839_3_zone"] = std::string(control::to_string(mf.sensitivity_zone));
      ax["model_crossover_hz"] = num(mf.crossover_hz);
      ax["model_phase_margin_deg"] = num(mf.phase_margin_deg);
      ax["points_measured"] = r.size();
      json points = json::array();
      double max_s_db = 0.0;
      double max_s_deg = 0.0;
      double max_s_hz = 0.0;  // where the level differs most
      double max_g_db = 0.0;
      double max_g_deg = 0.0;
      std::size_t coherent = 0;
      std::size_t coherent_g = 0;
      for (const control::MeasuredResponse& m : r) {
        const double w = 2.0 * std::numbers::pi * m.frequency_hz;
        const std::complex<double> l = loops[a](w);
        const std::complex<double> sm = control::sensitivity(l);
        const std::complex<double> gm = loops[a].plant_response(w);
        const double ds_db = control::db(std::abs(m.sensitivity)) - control::db(std::abs(sm));
        const double ds_deg = deg(m.sensitivity / sm);
        const double dg_db = control::db(std::abs(m.plant)) - control::db(std::abs(gm));
        const double dg_deg = deg(m.plant / gm);
        if (m.sensitivity_coherence >= kCoherent) {
          ++coherent;
          if (std::abs(ds_db) > max_s_db) max_s_hz = m.frequency_hz;
          max_s_db = std::max(max_s_db, std::abs(ds_db));
          max_s_deg = std::max(max_s_deg, std::abs(ds_deg));
        }
        if (m.plant_coherence >= kCoherent) {
          ++coherent_g;
          max_g_db = std::max(max_g_db, std::abs(dg_db));
          max_g_deg = std::max(max_g_deg, std::abs(dg_deg));
        }
        points.push_back({{"frequency_hz", m.frequency_hz},
                          {"s_db", num(control::db(std::abs(m.sensitivity)))},
                          {"s_deg", num(deg(m.sensitivity))},
                          {"t_db", num(control::db(std::abs(m.complementary)))},
                          {"t_deg", num(deg(m.complementary))},
                          {"l_db", num(control::db(std::abs(m.open_loop)))},
                          {"l_deg", num(deg(m.open_loop))},
                          {"g_db", num(control::db(std::abs(m.plant)))},
                          {"g_deg", num(deg(m.plant))},
                          {"s_coherence", num(m.sensitivity_coherence)},
                          {"s_db_stderr", num(m.sensitivity_db_stderr)},
                          {"s_deg_stderr", num(m.sensitivity_deg_stderr)},
                          {"g_coherence", num(m.plant_coherence)},
                          {"g_db_stderr", num(m.plant_db_stderr)},
                          {"g_deg_stderr", num(m.plant_deg_stderr)},
                          {"model_s_db", num(control::db(std::abs(sm)))},
                          {"model_s_deg", num(deg(sm))},
                          {"model_g_db", num(control::db(std::abs(gm)))},
                          {"model_g_deg", num(deg(gm))}});
      }
      const Peak peak = peak_of(r);
      ax["measured_peak_sensitivity_db"] = r.empty() ? json() : num(peak.db);
      ax["measured_peak_sensitivity_hz"] = r.empty() ? json() : num(peak.hz);
      ax["measured_peak_grid_db"] = r.empty() ? json() : num(peak.grid_db);
      ax["measured_iso_14839_3_zone"] =
          r.empty() ? json()
                    : json(std::string(control::to_string(control::sensitivity_zone(peak.db))));
      ax["peak_difference_db"] = r.empty() ? json() : num(peak.db - mf.peak_sensitivity_db);
      crossover_of(r, ax);
      ax["coherent_points"] = coherent;
      ax["max_sensitivity_difference_db"] = max_s_db;
      ax["max_sensitivity_difference_deg"] = max_s_deg;
      ax["max_sensitivity_difference_hz"] = max_s_hz;
      ax["coherent_plant_points"] = coherent_g;
      ax["max_plant_difference_db"] = max_g_db;
      ax["max_plant_difference_deg"] = max_g_deg;
      ax["points"] = std::move(points);
      axes[names[a]] = std::move(ax);
    }
    j["axes"] = std::move(axes);
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace ambd::sim
