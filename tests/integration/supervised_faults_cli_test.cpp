// The fault scenarios of issue 5 through `ambd simulate` with the supervisor in the loop
// (config/scenarios/faults/), each judged from its report: the events with their times, the
// zones, the command steps, the touchdowns.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "cli_run.hpp"

namespace ambd::test {
namespace {

using nlohmann::json;

json simulate(const std::string& scenario) {
  const auto out = scratch_path("ambd_faults", scenario.substr(scenario.rfind('/') + 1));
  const CliRun run = run_ambd("simulate " + repo_path(scenario) + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  return read_json_file(out);
}

// The first event of type (and, if given, of reason and target state); null if none.
json first_event(const json& report, const std::string& type, const std::string& reason = "",
                 const std::string& to = "") {
  for (const json& e : report["events"]) {
    if (e["type"] != type) continue;
    if (!reason.empty() && e.value("reason", "") != reason) continue;
    if (!to.empty() && e.value("to", "") != to) continue;
    return e;
  }
  return nullptr;
}

void expect_nothing_non_finite(const json& s) {
  EXPECT_EQ(s["non_finite_applied"], 0);
  EXPECT_EQ(s["non_finite_commands"], 0);
}

// The speed at which a rotor dropped from the centre meets the touchdown ring with the coils
// off (model A, config/plants/paper_a.json): y'' = (k_x / m) y - g from rest at 0 reaches
// -c at cosh(w t) = 1 + c w^2 / g, with speed (g / w) sinh(w t).
double free_drop_speed_m_s() {
  const double k_x = 2.8e6, m = 25.98, g = 9.81, c = 250e-6;
  const double w = std::sqrt(k_x / m);
  const double ch = 1.0 + c * w * w / g;
  return g / w * std::sqrt(ch * ch - 1.0);
}

void expect_bumpless_fallback(const json& r) {
  ASSERT_TRUE(r["ok"]) << r.dump(1);
  const json& s = r["supervised"];
  ASSERT_FALSE(s["diverged_t_s"].is_null()) << "the unstable theta did not diverge";
  ASSERT_FALSE(s["fallback_t_s"].is_null());
  // From the monitor's trip (the metric crossing its threshold) to PID mode, and to the end
  // of the harmonic fade.
  EXPECT_LE(s["fallback_latency_s"].get<double>(), 0.020);
  EXPECT_LE(s["fade_complete_t_s"].get<double>() - s["diverged_t_s"].get<double>(), 0.020);
  const json fb = first_event(r, "transition", "notch_diverged", "fallback");
  ASSERT_FALSE(fb.is_null());
  EXPECT_EQ(r["final_state"], "fallback");
  // The rotor stays in zone A/B, touches nothing.
  EXPECT_TRUE(s["worst_zone"] == "A" || s["worst_zone"] == "B") << s["worst_zone"];
  EXPECT_EQ(r["touchdowns"], 0);
  // Bumpless (docs/scenario.md, "supervised"): the hand-over step and every step in
  // fallback stay within the command's own steps while it was compensating.
  const double compensating = s["max_command_step_A_by_state"]["compensating"].get<double>();
  EXPECT_LE(s["handover_step_A"].get<double>(), compensating);
  EXPECT_LE(s["max_command_step_A_by_state"]["fallback"].get<double>(), compensating);
  expect_nothing_non_finite(s);
}

TEST(SupervisedFaults, NotchDivergenceFallsBackToPidWithin20msBumplessly) {
  expect_bumpless_fallback(simulate("config/scenarios/faults/notch_divergence.json"));
}

TEST(SupervisedFaults, DivergenceInAWronglyScheduledBandFallsBackTheSame) {
  // After 2 s of converged compensation (the RC's memory full), the speed enters the band.
  const json r = simulate("config/scenarios/faults/notch_divergence_band.json");
  expect_bumpless_fallback(r);
  EXPECT_GT(r["supervised"]["diverged_t_s"].get<double>(), 6.0);
}

TEST(SupervisedFaults, StableThetaDoesNotFallBack) {
  // The control case of the divergence scenario: the same run with the stable schedule.
  const auto in = scratch_path("ambd_faults", "stable_theta_in.json");
  json scenario = read_json_file(repo_path("config/scenarios/faults/notch_divergence.json"));
  scenario["supervisor"] = "config/supervisor/supervisor.json";
  write_json_file(in, scenario);
  const json r = simulate(in.string());
  EXPECT_EQ(r["final_state"], "compensating");
  EXPECT_TRUE(r["supervised"]["diverged_t_s"].is_null());
}

void expect_sensor_trip(const json& r, double detect_s) {
  ASSERT_TRUE(r["ok"]) << r.dump(1);
  const json& s = r["supervised"];
  expect_nothing_non_finite(s);
  const json start = first_event(r, "fault_start");
  const json trip = first_event(r, "transition", "sensor_fault", "faulted");
  ASSERT_FALSE(start.is_null());
  ASSERT_FALSE(trip.is_null());
  // Detection (stuck: sanity.stuck_samples) plus bad_sample_dwell_s, and a period of slack.
  EXPECT_LE(trip["t_s"].get<double>() - start["t_s"].get<double>(), detect_s + 0.0005 + 2e-4);
  EXPECT_EQ(r["final_state"], "faulted");
  // Nothing touched down before the trip, and the drop is no harder than a drop from the
  // centre with the coils off: the fault did not throw the rotor first.
  ASSERT_GE(s["touchdowns"].size(), 1u);
  for (const json& t : s["touchdowns"]) {
    EXPECT_EQ(t["state"], "faulted");
    EXPECT_LE(t["radial_speed_m_s"].get<double>(), 1.05 * free_drop_speed_m_s());
  }
}

TEST(SupervisedFaults, DisplacementSensorNaNTripsWithoutANonFiniteCommand) {
  expect_sensor_trip(simulate("config/scenarios/faults/sensor_nan.json"), 0.0);
}

TEST(SupervisedFaults, StuckDisplacementSensorIsDetectedAndTrips) {
  expect_sensor_trip(simulate("config/scenarios/faults/sensor_stuck.json"), 0.010);
}

TEST(SupervisedFaults, UnbalanceStepAlarmsThenTripsThenLands) {
  const json r = simulate("config/scenarios/faults/unbalance_step.json");
  ASSERT_TRUE(r["ok"]) << r.dump(1);
  const json zone_c = first_event(r, "alarm_raised", "zone_c");
  const json zone_d = first_event(r, "alarm_raised", "zone_d");
  const json trip = first_event(r, "transition", "zone_d", "landing");
  const json landed = first_event(r, "transition", "landing_complete", "faulted");
  ASSERT_FALSE(zone_c.is_null());
  ASSERT_FALSE(zone_d.is_null());
  ASSERT_FALSE(trip.is_null());
  ASSERT_FALSE(landed.is_null());
  EXPECT_LT(zone_c["t_s"].get<double>(), trip["t_s"].get<double>());
  EXPECT_LE(zone_c["t_s"].get<double>(), zone_d["t_s"].get<double>());
  // The trip waits zone_d_dwell_s (0.1 s) in zone D.
  EXPECT_NEAR(trip["t_s"].get<double>() - zone_d["t_s"].get<double>(), 0.1, 2e-4);
  EXPECT_LT(trip["t_s"].get<double>(), landed["t_s"].get<double>());
  EXPECT_EQ(r["final_state"], "faulted");
  EXPECT_EQ(r["supervised"]["worst_zone"], "D");
  expect_nothing_non_finite(r["supervised"]);
}

TEST(SupervisedFaults, SpeedSignalLossSwitchesCompensationOff) {
  const json r = simulate("config/scenarios/faults/speed_loss.json");
  ASSERT_TRUE(r["ok"]) << r.dump(1);
  const json start = first_event(r, "fault_start");
  const json off = first_event(r, "transition", "speed_lost", "levitated");
  ASSERT_FALSE(off.is_null());
  EXPECT_EQ(off["state"], "compensating");
  // compensation.speed_loss_dwell_s (1 ms) and a period.
  EXPECT_LE(off["t_s"].get<double>() - start["t_s"].get<double>(), 0.001 + 2e-4);
  EXPECT_EQ(r["final_state"], "levitated");
  EXPECT_EQ(r["touchdowns"], 0);
  EXPECT_EQ(r["supervised"]["worst_zone"], "A");
  expect_nothing_non_finite(r["supervised"]);
}

TEST(SupervisedFaults, LoopOverrunStreakTripsToLandingAndAStallIsCounted) {
  const json over = simulate("config/scenarios/faults/loop_overrun.json");
  const json trip = first_event(over, "transition", "overrun_streak", "landing");
  ASSERT_FALSE(trip.is_null());
  // overrun_streak_limit (10) late periods from the fault's start.
  EXPECT_NEAR(trip["t_s"].get<double>() - first_event(over, "fault_start")["t_s"].get<double>(),
              10 * 1e-4, 1.5e-4);
  EXPECT_GE(over["supervised"]["overruns"].get<int>(), 10);

  const json stall = simulate("config/scenarios/faults/loop_stall.json");
  EXPECT_EQ(stall["supervised"]["overruns"], 1);
  const json late = first_event(stall, "overrun");
  ASSERT_FALSE(late.is_null());
  EXPECT_NEAR(late["late_s"].get<double>(), 0.003, 1.5e-4);
  EXPECT_EQ(stall["final_state"], "levitated");
}

}  // namespace
}  // namespace ambd::test
