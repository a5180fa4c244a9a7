#include "daemon/sim/supervised_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "control/controllers/compensation_control.hpp"
#include "daemon/config/live_param_validation.hpp"
#include "daemon/config/live_params.hpp"
#include "daemon/config/operator_script.hpp"
#include "daemon/config/runout_table_json.hpp"
#include "daemon/records/event_log.hpp"
#include "daemon/records/live_param_service.hpp"
#include "daemon/rig/fault_injector.hpp"
#include "daemon/rig/fault_rig.hpp"
#include "daemon/rig/sim_rig.hpp"
#include "daemon/rt/period_lateness.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "daemon/sim/report_windows.hpp"
#include "daemon/sim/sensitivity_measurement.hpp"
#include "supervisor/supervisor.hpp"

namespace ambd::sim {
namespace {

using control::AxisArray;
using supervisor::State;

// Loop notices of one kind reported as events, at most (the rest are counted).
constexpr int kNoticeEventsPerKind = 20;

Event event_of(const daemon::LoopEvent& e) {
  Event out;
  out.t_s = e.t_s;
  switch (e.kind) {
    case daemon::LoopEvent::Kind::kSupervisor: {
      const supervisor::Event& ev = e.event;
      out.type = std::string(supervisor::to_string(ev.type));
      out.detail["reason"] = std::string(supervisor::to_string(ev.reason));
      // As in the daemon's event log: a transition goes from -> to, any other event
      // happens in a state.
      if (ev.type == supervisor::EventType::kTransition) {
        out.detail["from"] = std::string(supervisor::to_string(ev.from));
        out.detail["to"] = std::string(supervisor::to_string(ev.to));
      } else {
        out.detail["state"] = std::string(supervisor::to_string(ev.from));
      }
      if (ev.command != supervisor::Reason::kNone) {
        out.detail["command"] = std::string(supervisor::to_string(ev.command));
      }
      out.detail["value"] = ev.value;
      break;
    }
    case daemon::LoopEvent::Kind::kReply:
      out.type = "command_reply";
      out.detail["command"] = std::string(supervisor::to_string(e.reply.type));
      out.detail["accepted"] = e.reply.accepted;
      if (!e.reply.accepted)
        out.detail["reason"] = std::string(supervisor::to_string(e.reply.reason));
      break;
    case daemon::LoopEvent::Kind::kNotice:
      out.type = std::string(daemon::to_string(e.notice));
      if (e.notice == daemon::LoopNotice::kOverrun) out.detail["late_s"] = e.value;
      out.detail["periods"] = e.count;
      if (e.notice == daemon::LoopNotice::kThetaOverrideEnded) out.detail["speed_hz"] = e.value;
      break;
    case daemon::LoopEvent::Kind::kRunoutCalibrated:
    case daemon::LoopEvent::Kind::kRunoutCalibrationUnsettled:
      out.type = std::string(daemon::runout_event_type(e.kind));
      out.detail["speed_hz"] = e.speed_hz;
      out.detail["revolution_change"] = e.value;
      break;
    case daemon::LoopEvent::Kind::kRunoutCalibrationAborted:
      out.type = std::string(daemon::runout_event_type(e.kind));
      out.detail["state"] =
          std::string(supervisor::to_string(static_cast<supervisor::State>(e.value)));
      break;
  }
  return out;
}

bool levitated_state(State st) {
  return st == State::kLevitated || st == State::kCompensating || st == State::kFallback;
}

// The largest radial speed over the planes (axes 2p, 2p+1) between two true positions.
double radial_speed_m_s(const AxisArray& before, const AxisArray& after, std::size_t axes,
                        double dt_s) {
  double v = 0.0;
  for (std::size_t p = 0; p + 1 < axes; p += 2) {
    const double r0 = std::hypot(before[p], before[p + 1]);
    const double r1 = std::hypot(after[p], after[p + 1]);
    v = std::max(v, (r1 - r0) / dt_s);
  }
  return v;
}

}  // namespace

SimulationResult run_supervised(Scenario& s) {
  SimulationResult res;
  res.scenario = s.name;
  res.control_rate_hz = s.control_rate_hz;
  const auto wall_start = std::chrono::steady_clock::now();
  const SupervisedSetup& setup = *s.supervised;
  const double Ts = s.control_period_s();
  const long steps = std::lround(s.duration_s * s.control_rate_hz);

  daemon::SimRigConfig rig_config;
  rig_config.delay_samples = s.computation_delay_samples;
  rig_config.motor_accel_hz_per_s = setup.motor_accel_hz_per_s;
  daemon::SimRig rig(std::move(s.plant), Ts, rig_config);
  plant::Plant& plant = rig.plant();
  const std::size_t axes = plant.axes();
  daemon::FaultInjector faults(s.faults, axes, s.seed);
  // The faults around the sim rig, as the daemon puts them around its rig; the loop faults are
  // played below on the simulated clock.
  daemon::FaultRig faulty_rig(rig, faults, dynamic_cast<::ambd::plant::UnbalanceStep*>(&plant));

  control::Controller& controller = *s.controller;
  auto* compensation = dynamic_cast<control::CompensationControl*>(&controller);
  supervisor::Supervisor supervisor(setup.config);
  auto commands = std::make_unique<daemon::CommandQueue>();
  auto events = std::make_unique<daemon::EventQueue>();
  auto telemetry = std::make_unique<daemon::TelemetryRing>();
  auto status_box = std::make_unique<daemon::StatusBox>();
  auto runout_box = std::make_unique<daemon::RunoutBox>();
  auto params_box = std::make_unique<daemon::LoopParamsBox>();
  daemon::LoopConfig loop_config = setup.loop;
  loop_config.rate_hz = s.control_rate_hz;
  daemon::LoopChannels channels{*commands,   *events,          *telemetry,
                                *status_box, runout_box.get(), params_box.get()};
  // measure_sensitivity: its plans in, the loop's records out.
  SensitivityMeasurements measurements;
  channels.excitation_plans = measurements.plans();
  channels.excitation_records = measurements.records();
  daemon::RtLoop loop(faulty_rig, controller, supervisor, loop_config, channels);
  // set_params: the daemon's path (validation over the schedule, the mailbox), no persistence.
  const config::LiveParamValidator validator(plant, controller, s.computation_delay_samples, Ts,
                                             supervisor.schedule());
  daemon::LiveParamService params(
      config::live_params_of(controller, loop_config.limiter, Ts, &setup.config), validator,
      *params_box, {});
  std::uint64_t params_revision_seen = 0;
  // The largest command step of each of the last 0.1 s of periods, for the hand-over's check.
  std::vector<double> recent_steps(static_cast<std::size_t>(std::max(1L, std::lround(0.1 / Ts))),
                                   0.0);
  std::size_t recent_next = 0;

  // Signals: the sample the loop saw, the command it wrote, then the plant's truth signals.
  for (const auto& a : plant.axis_names()) res.signal_names.push_back(a);
  for (const auto& a : plant.axis_names()) res.signal_names.push_back("i_ref_" + a);
  const std::size_t plant_first = res.signal_names.size();
  for (const auto& n : plant.signal_names()) res.signal_names.push_back(n);
  std::vector<double> row(res.signal_names.size(), 0.0);
  std::vector<double> truth(plant.signal_names().size(), 0.0);
  WindowRecorders recorders(s, steps, row.size());
  // The rotor's true position per axis: "<axis>_true" among the plant's signals.
  std::vector<std::size_t> true_index;
  for (const auto& a : plant.axis_names()) {
    const auto names = plant.signal_names();
    const auto it = std::find(names.begin(), names.end(), a + "_true");
    true_index.push_back(static_cast<std::size_t>(it - names.begin()));
  }
  auto true_position = [&] {
    plant.signals(truth);
    AxisArray p{};
    for (std::size_t a = 0; a < axes; ++a) {
      p[a] = true_index[a] < truth.size() ? truth[true_index[a]] : 0.0;
    }
    return p;
  };

  SupervisedSummary sum;
  control::CompensationStatus status_seen{};
  if (compensation != nullptr) status_seen = compensation->compensation_status();
  std::size_t next_command = 0;
  std::uint32_t next_id = 1;
  int touchdowns_seen = plant.touchdowns();
  AxisArray position_before = true_position();
  AxisArray position_now = position_before;
  AxisArray previous_command{};
  bool previous_coils = false;
  State previous_state = State::kIdle;
  long hold_periods = 0;
  double stall_late_s = 0.0;
  bool was_stalled = false;
  std::array<int, 7> notice_events{};
  std::vector<std::string> zone_names{"A", "B", "C", "D"};

  auto step_held = [&] {
    daemon::RigCommand held = loop.last_command();
    (void)faulty_rig.write(held);
  };

  long k = 0;
  for (; k < steps; ++k) {
    const double t = static_cast<double>(k) * Ts;
    if (!s.speed_profile.empty()) rig.impose_speed_hz(s.speed_hz_at(t));

    // Scenario commands: operator commands through the loop's queue (one taken per period).
    while (next_command < s.commands.size() && s.commands[next_command].t_s <= t + 0.5 * Ts) {
      const config::TimedCommand& c = s.commands[next_command++];
      Event e{t, "command", {{"command", c.name}}};
      if (c.kind == config::CommandKind::kMeasureSensitivity) {
        e.detail["id"] = next_id;
        measurements.start(c, next_id++, t, loop.last_sample().measurement.speed_hz);
      } else if (c.kind == config::CommandKind::kSetParams) {
        const daemon::ParamAnswer a =
            params.change({c.params, "scenario", c.why, false},
                          loop.last_sample().measurement.speed_hz, loop.last_command().coils_on,
                          loop.last_decision().mode == supervisor::ControllerMode::kCompensating);
        e.detail["status"] = a.status;
        e.detail["answer"] = nlohmann::json::parse(a.body.dump());
      } else if (const auto command = daemon::operator_command(c, next_id)) {
        if (c.kind == config::CommandKind::kSetSpeed) e.detail["speed_hz"] = c.speed_hz;
        if (c.kind == config::CommandKind::kCalibrateRunout) e.detail["duration_s"] = c.duration_s;
        e.detail["id"] = next_id++;
        e.detail["queued"] = commands->try_push(*command);
      }
      res.events.push_back(std::move(e));
    }

    // Fault starts and ends, by the rig's clock (the plant's time, this period's).
    bool stalled = false;
    for (std::size_t i = 0; i < faults.size(); ++i) {
      const daemon::FaultSpec& f = faults.spec(i);
      if (f.kind == daemon::FaultKind::kStall && f.active_at(plant.time_s())) stalled = true;
    }

    if (stalled != was_stalled) {
      // The injector does not see a stall's periods (none runs): reported here.
      res.events.push_back(
          {t, stalled ? "fault_start" : "fault_end", {{"component", "loop"}, {"kind", "stall"}}});
      was_stalled = stalled;
    }
    if (hold_periods > 0 || stalled) {
      // A missed deadline (overrun) or a stalled loop: no period runs, the command holds.
      if (hold_periods > 0) --hold_periods;
      if (stalled) stall_late_s += Ts;
      step_held();
    } else {
      if (stall_late_s > 0.0) {
        loop.record_timing(stall_late_s, t);
        stall_late_s = 0.0;
      }
      loop.period(t);
      // The loop's own work takes no simulated time; an overrun fault adds its extra time.
      const daemon::PeriodLateness lateness = daemon::lateness_of(faults.loop_extra_s(), Ts);
      loop.record_timing(lateness.late_s, t);
      hold_periods = lateness.skipped;
      for (std::size_t i = 0; i < faults.size(); ++i) {
        if (!faults.started(i) && !faults.ended(i)) continue;
        const daemon::FaultSpec& f = faults.spec(i);
        Event e{t,
                faults.started(i) ? "fault_start" : "fault_end",
                {{"component", std::string(daemon::to_string(f.component))},
                 {"kind", std::string(daemon::to_string(f.kind))}}};
        if (f.component == daemon::FaultComponent::kDisplacementSensor ||
            f.component == daemon::FaultComponent::kCurrentSensor ||
            f.component == daemon::FaultComponent::kAmplifier) {
          e.detail["axis"] = plant.axis_names()[f.axis];
        }
        res.events.push_back(std::move(e));
      }
    }

    daemon::LoopEvent le;
    while (events->try_pop(le)) {
      if (le.kind == daemon::LoopEvent::Kind::kNotice) {
        const auto n = static_cast<std::size_t>(le.notice);
        if (n < notice_events.size() && ++notice_events[n] > kNoticeEventsPerKind) continue;
      }
      Event e = event_of(le);
      control::RunoutTable table;
      if (le.kind == daemon::LoopEvent::Kind::kRunoutCalibrated && runout_box->try_read(table)) {
        e.detail["table"] = config::runout_table_json(table, plant.axis_names());
      }
      if (e.type == "transition" && e.detail["from"] == "compensating" &&
          e.detail["to"] == "fallback" && !sum.fallback_t_s) {
        sum.fallback_t_s = e.t_s;
      }
      res.events.push_back(std::move(e));
    }
    daemon::TelemetryRecord rec;
    while (telemetry->try_pop(rec)) {
    }
    measurements.drain(res.events);

    const supervisor::Decision& d = loop.last_decision();
    const daemon::RigCommand& cmd = loop.last_command();
    if (compensation != nullptr) {
      const control::CompensationStatus st = compensation->compensation_status();
      if (!(st == status_seen)) {
        if (st.diverged && !status_seen.diverged) {
          res.events.push_back({t, "notch_diverged", {}});
          if (!sum.diverged_t_s) sum.diverged_t_s = t;
        }
        status_seen = st;
      }
    }
    if (sum.fallback_t_s && !sum.fade_complete_t_s && d.compensation_weight <= 0.0) {
      sum.fade_complete_t_s = t;
      res.events.push_back({t, "fade_complete", {}});
    }

    // Figures of this period.
    ++sum.periods;
    for (std::size_t a = 0; a < axes; ++a) {
      if (!std::isfinite(cmd.current_ref_A[a]) || !std::isfinite(rig.applied_A()[a])) {
        ++sum.non_finite_applied;
      }
    }
    if (cmd.coils_on && previous_coils) {
      double step = 0.0;
      for (std::size_t a = 0; a < axes; ++a) {
        step = std::max(step, std::abs(cmd.current_ref_A[a] - previous_command[a]));
      }
      sum.max_command_step_A = std::max(sum.max_command_step_A, step);
      // A live parameter set taken this period: its step against the loop's own steps.
      if (loop.counters().params_revision != params_revision_seen) {
        params_revision_seen = loop.counters().params_revision;
        res.events.push_back(
            {t,
             "params_taken",
             {{"revision", params_revision_seen},
              {"command_step_A", step},
              {"max_step_before_A", *std::max_element(recent_steps.begin(), recent_steps.end())}}});
      }
      recent_steps[recent_next] = step;
      recent_next = (recent_next + 1) % recent_steps.size();
      if (d.state == State::kFallback && previous_state == State::kCompensating &&
          !sum.handover_step_A) {
        sum.handover_step_A = step;
      }
      double& by_state =
          sum.max_command_step_A_by_state[std::string(supervisor::to_string(d.state))];
      by_state = std::max(by_state, step);
    }
    previous_command = cmd.current_ref_A;
    previous_coils = cmd.coils_on;
    if (levitated_state(d.state)) {
      const auto z = static_cast<std::size_t>(d.zone);
      sum.zone_time_s[zone_names[std::min<std::size_t>(z, 3)]] += Ts;
      if (zone_names[std::min<std::size_t>(z, 3)] > sum.worst_zone) {
        sum.worst_zone = zone_names[std::min<std::size_t>(z, 3)];
      }
      sum.max_displacement_fraction =
          std::max(sum.max_displacement_fraction, d.displacement_fraction);
    }

    position_before = position_now;
    position_now = true_position();
    if (plant.touchdowns() != touchdowns_seen) {
      touchdowns_seen = plant.touchdowns();
      Touchdown td{t + Ts, radial_speed_m_s(position_before, position_now, axes, Ts),
                   std::string(supervisor::to_string(d.state))};
      res.events.push_back({td.t_s,
                            "touchdown",
                            {{"count", touchdowns_seen},
                             {"radial_speed_m_s", td.radial_speed_m_s},
                             {"state", td.state}}});
      sum.touchdowns.push_back(td);
    }

    if (recorders.wanted(k)) {
      const control::Measurement& m = loop.last_sample().measurement;
      for (std::size_t a = 0; a < axes; ++a) {
        row[a] = m.displacement_m[a];
        row[axes + a] = cmd.current_ref_A[a];
      }
      for (std::size_t i = 0; i < truth.size(); ++i) row[plant_first + i] = truth[i];
      recorders.record(k, row, rig.motor_speed_hz());
    }

    bool escaped = !plant.finite();
    for (std::size_t a = 0; a < axes; ++a) {
      escaped = escaped || !(std::abs(position_now[a]) < kDivergedDisplacement_m);
    }
    if (escaped) {
      res.ok = false;
      res.reason = "rotor state diverged at t = " + std::to_string(t) + " s";
      ++k;
      break;
    }
    previous_state = d.state;
  }
  const daemon::LoopStatus& counters = loop.counters();
  sum.bad_samples = counters.bad_samples;
  sum.non_finite_commands = counters.non_finite_commands;
  sum.overruns = counters.overruns;
  sum.ring_contacts = loop.last_decision().ring_contacts;
  res.sim_time_s = static_cast<double>(k) * Ts;
  res.touchdowns = plant.touchdowns();
  res.touchdown_rings = touchdown_report(plant);
  res.final_state = !res.ok ? "failed" : std::string(supervisor::to_string(supervisor.state()));
  if (!res.ok) res.events.push_back({res.sim_time_s, "diverged", {{"reason", res.reason}}});
  res.windows = recorders.results(s, res.signal_names);
  res.supervised = std::move(sum);
  res.measurements = measurements.report(s);
  res.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return res;
}

nlohmann::json supervised_json(const SupervisedSummary& s) {
  using nlohmann::json;
  auto optional = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json touchdowns = json::array();
  double landing_speed = 0.0;
  for (const Touchdown& t : s.touchdowns) {
    touchdowns.push_back(
        {{"t_s", t.t_s}, {"radial_speed_m_s", t.radial_speed_m_s}, {"state", t.state}});
    landing_speed = std::max(landing_speed, t.radial_speed_m_s);
  }
  json j = {{"worst_zone", s.worst_zone},
            {"zone_time_s", s.zone_time_s},
            {"max_displacement_fraction", s.max_displacement_fraction},
            {"max_command_step_A", s.max_command_step_A},
            {"max_command_step_A_by_state", s.max_command_step_A_by_state},
            {"periods", s.periods},
            {"bad_samples", s.bad_samples},
            {"non_finite_commands", s.non_finite_commands},
            {"non_finite_applied", s.non_finite_applied},
            {"overruns", s.overruns},
            {"touchdowns", touchdowns},
            {"ring_contacts", s.ring_contacts},
            {"max_touchdown_speed_m_s", landing_speed},
            {"diverged_t_s", optional(s.diverged_t_s)},
            {"fallback_t_s", optional(s.fallback_t_s)},
            {"fade_complete_t_s", optional(s.fade_complete_t_s)}};
  j["handover_step_A"] = optional(s.handover_step_A);
  if (s.diverged_t_s && s.fallback_t_s) {
    j["fallback_latency_s"] = *s.fallback_t_s - *s.diverged_t_s;
  }
  return j;
}

}  // namespace ambd::sim
