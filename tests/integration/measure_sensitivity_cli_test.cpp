// measure_sensitivity through `ambd simulate` as a user runs it (issue 14, docs/commissioning.md):
// on the sim rig with sensor noise on, the measured S agrees with the model's where the
// coherence is high and its peak with the computed one; on a plant 20 % stiffer than the model
// it does not, and the report says by how much; a trip, a land or a start outside levitated
// stops or refuses the excitation in the period it is due.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "cli_run.hpp"

namespace ambd::test {
namespace {

using nlohmann::json;

constexpr double kPeriod_s = 1e-4;

// The shipped scenario, shortened for a test: one axis (x) over the range around the peak,
// the run ending after the measurement.
json shortened(const std::string& scenario) {
  json j = read_shipped_json(scenario);
  json& m = j["commands"][1];
  EXPECT_EQ(m["command"], "measure_sensitivity");
  m["axes"] = {"x"};
  m["from_hz"] = 60;
  m["to_hz"] = 2000;
  j["duration_s"] = 5.0;
  return j;
}

json simulate(const json& scenario, const std::string& name) {
  const auto in = scratch_path("ambd_measure", name + ".json");
  const auto out = scratch_path("ambd_measure", name + "_report.json");
  write_json_file(in, scenario);
  const CliRun run = run_ambd("simulate " + in.string() + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  return read_json_file(out);
}

json first_event(const json& report, const std::string& type) {
  for (const json& e : report["events"]) {
    if (e["type"] == type) return e;
  }
  return nullptr;
}

TEST(MeasureSensitivityCli, MeasuredSensitivityAgreesWithTheModelUnderNoise) {
  // The shipped scenario as it is: both axes, 10 Hz - 2 kHz, 20 points per decade, noise on.
  const json r =
      simulate(read_shipped_json("config/scenarios/measure_sensitivity_pid.json"), "pid");
  ASSERT_TRUE(r["ok"]) << r.dump(1);
  ASSERT_EQ(r["measurements"].size(), 1u) << r.dump(1);
  const json& m = r["measurements"][0];
  EXPECT_EQ(m["status"], "finished") << m.dump(1);
  for (const char* axis : {"x", "y"}) {
    const json& x = m["axes"][axis];
    EXPECT_EQ(x["points_measured"], 48);
    ASSERT_GE(x["coherent_points"].get<int>(), 40) << x.dump(1);
    EXPECT_LE(x["max_sensitivity_difference_db"].get<double>(), 0.5) << x.dump(1);
    EXPECT_LE(x["max_sensitivity_difference_deg"].get<double>(), 3.0) << x.dump(1);
    EXPECT_LE(std::abs(x["measured_peak_sensitivity_db"].get<double>() -
                       x["model_peak_sensitivity_db"].get<double>()),
              0.3)
        << x.dump(1);
    EXPECT_EQ(x["measured_iso_14839_3_zone"], x["model_iso_14839_3_zone"]);
    // The plant G from the same run, where its coherence is high.
    ASSERT_GE(x["coherent_plant_points"].get<int>(), 30) << x.dump(1);
    EXPECT_LE(x["max_plant_difference_db"].get<double>(), 0.5) << x.dump(1);
    EXPECT_LE(x["max_plant_difference_deg"].get<double>(), 3.0) << x.dump(1);
    // The crossover and phase margin from the measured L against the model's.
    EXPECT_NEAR(x["measured_crossover_hz"].get<double>(), x["model_crossover_hz"].get<double>(),
                2.0);
    EXPECT_NEAR(x["measured_phase_margin_deg"].get<double>(),
                x["model_phase_margin_deg"].get<double>(), 1.0);
    // Each point's curves are in the report, with their confidence.
    const json& p = x["points"][0];
    for (const char* key : {"frequency_hz", "s_db", "s_deg", "t_db", "l_db", "g_db", "s_coherence",
                            "s_db_stderr", "model_s_db"}) {
      EXPECT_TRUE(p.contains(key)) << key;
    }
  }
  EXPECT_FALSE(first_event(r, "excitation_finished").is_null());
}

TEST(MeasureSensitivityCli, APlantOffTheModelIsSeenAndQuantified) {
  const json r =
      simulate(read_shipped_json("config/scenarios/measure_sensitivity_pid_kx_plus20.json"), "kx");
  ASSERT_TRUE(r["ok"]) << r.dump(1);
  const json& x = r["measurements"][0]["axes"]["x"];
  // The stiffer plant: at low frequency |G| ~ k_i / k_x is 20 log10(1 / 1.2) = -1.58 dB off the
  // model's, and S with it; the report says where and by how much.
  const json& low = x["points"][0];
  EXPECT_NEAR(low["g_db"].get<double>() - low["model_g_db"].get<double>(),
              20.0 * std::log10(1.0 / 1.2), 0.1)
      << low.dump(1);
  EXPECT_GE(x["max_sensitivity_difference_db"].get<double>(), 1.5) << x.dump(1);
  EXPECT_LE(x["max_sensitivity_difference_hz"].get<double>(), 30.0) << x.dump(1);
  EXPECT_GE(x["max_plant_difference_db"].get<double>(), 1.4) << x.dump(1);
  EXPECT_TRUE(x.contains("peak_difference_db"));
}

TEST(MeasureSensitivityCli, ATripStopsTheExcitationInItsPeriod) {
  json j = shortened("config/scenarios/measure_sensitivity_pid.json");
  j["fault_injection"] = {
      {"enabled", true},
      {"faults",
       {{{"t_s", 1.5}, {"component", "displacement_sensor"}, {"axis", "x"}, {"kind", "garbage"}}}}};
  const json r = simulate(j, "trip");
  const json stopped = first_event(r, "excitation_stopped");
  ASSERT_FALSE(stopped.is_null()) << r["events"].dump(1);
  EXPECT_EQ(stopped["reason"], "left_levitated");
  EXPECT_EQ(r["measurements"][0]["status"], "stopped");
  // The transition out of levitated and the stop: the same period.
  json left = nullptr;
  for (const json& e : r["events"]) {
    if (e["type"] == "transition" && e["from"] == "levitated") {
      left = e;
      break;
    }
  }
  ASSERT_FALSE(left.is_null());
  EXPECT_LE(std::abs(stopped["t_s"].get<double>() - left["t_s"].get<double>()), kPeriod_s);
}

TEST(MeasureSensitivityCli, LandStopsItAndIdleRefusesIt) {
  json j = shortened("config/scenarios/measure_sensitivity_pid.json");
  j["commands"].push_back({{"t_s", 1.3}, {"command", "land"}});
  json early = j["commands"][1];
  early["t_s"] = 0.0;
  j["commands"].push_back(early);
  const json r = simulate(j, "land");
  const json refused = first_event(r, "excitation_refused");
  ASSERT_FALSE(refused.is_null()) << r["events"].dump(1);
  EXPECT_EQ(refused["reason"], "not_levitated");
  const json stopped = first_event(r, "excitation_stopped");
  ASSERT_FALSE(stopped.is_null()) << r["events"].dump(1);
  EXPECT_NEAR(stopped["t_s"].get<double>(), 1.3, 2 * kPeriod_s);
  EXPECT_EQ(stopped["state"], "landing");
}

TEST(MeasureSensitivityCli, BadStepsAreRefusedWithTheirKey) {
  json j = shortened("config/scenarios/measure_sensitivity_pid.json");
  j["commands"][1]["to_hz"] = 6000;
  CliRun run = run_ambd("simulate " + [&] {
    const auto p = scratch_path("ambd_measure", "bad.json");
    write_json_file(p, j);
    return p.string();
  }());
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("to_hz"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace ambd::test
