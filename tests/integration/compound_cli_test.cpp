// Paper A's compound harmonic-suppression controller through the real `ambd simulate`: the
// 200 Hz results the issue asks for (every force harmonic 40 dB below PID only, within 3 dB of
// its final level 0.5 s after switching on), PID + RC's known 1x limit, the slow-roll runout
// calibration, and the fallback to PID when the notch phase is wrong.
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "harmonic_report.hpp"

namespace {

namespace fs = std::filesystem;

using ambd::test::CliRun;
using ambd::test::run_ambd;

std::string repo(const std::string& relative) {
  return ambd::test::repo_path(relative);
}
fs::path temp_path(const std::string& name) {
  return ambd::test::scratch_path("ambd_compound_cli_test", name);
}
nlohmann::json read_json(const fs::path& p) {
  return ambd::test::read_json_file(p);
}

nlohmann::json simulate(const std::string& scenario_path, const std::string& tag) {
  const fs::path out = temp_path(tag + ".json");
  const CliRun r = run_ambd("simulate " + scenario_path + " --quiet --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_json(out);
}

const auto& kOrders = ambd::test::kForceOrders;
using ambd::test::enable_time;
using ambd::test::held_after;
using ambd::test::level;
using ambd::test::series;

TEST(CompoundCli, PaperA200HzForceHarmonicsFortyDbBelowPidWithinHalfASecond) {
  const nlohmann::json rep = simulate(repo("config/scenarios/paper_a_compound_200hz.json"), "c200");
  ASSERT_TRUE(rep.at("ok").get<bool>());
  EXPECT_EQ(rep.at("touchdowns").get<int>(), 0);
  const double t_on = enable_time(rep);
  ASSERT_GT(t_on, 0.0);
  for (const char* o : kOrders) {
    SCOPED_TRACE(std::string("force ") + o + "x");
    const double pid = level(rep, "pid", "f_x", o);
    const double final_level = level(rep, "final", "f_x", o);
    EXPECT_LT(final_level, pid - 40.0);
    const auto s = series(rep, "f_x", o);
    ASSERT_GT(s.size(), 10u);
    // Within 3 dB of the final level (the series' last window), from 0.5 s after switching on.
    EXPECT_LE(held_after(s, ambd::test::settle_bound_db(s)) - t_on, 0.5 + 1e-9);
    EXPECT_LE(held_after(s, pid - 40.0) - t_on, 0.5 + 1e-9);
  }
  // The y axis as well: the compensation acts on the whole bearing plane.
  for (const char* o : kOrders) {
    EXPECT_LT(level(rep, "final", "f_y", o), level(rep, "pid", "f_y", o) - 40.0) << o;
  }
  // Before switching on, the PID-only levels are paper A's Fig 10(a) currents.
  EXPECT_NEAR(level(rep, "pid", "i_x", "1"), -14.8, 0.5);
  EXPECT_NEAR(level(rep, "pid", "i_x", "3"), -28.6, 0.5);
  EXPECT_NEAR(level(rep, "pid", "i_x", "5"), -33.3, 0.5);
}

TEST(CompoundCli, SlowRollCalibrationReportsThePlantsRunout) {
  const nlohmann::json rep = simulate(repo("config/scenarios/paper_a_compound_200hz.json"), "cal");
  const nlohmann::json* table = nullptr;
  for (const auto& e : rep.at("events")) {
    if (e.at("type") == "runout_calibrated") table = &e.at("table");
  }
  ASSERT_NE(table, nullptr);
  // config/plants/paper_a.json: 1x runout 0.20 um at phase 0 on x, y lagging by 90 deg.
  const auto& x = table->at("per_axis").at(0).at(0);
  const auto& y = table->at("per_axis").at(1).at(0);
  EXPECT_EQ(x.at("order").get<int>(), 1);
  EXPECT_NEAR(x.at("amplitude_m").get<double>(), 0.20e-6, 0.004e-6);
  EXPECT_NEAR(x.at("phase_deg").get<double>(), 0.0, 1.0);
  EXPECT_NEAR(y.at("amplitude_m").get<double>(), 0.20e-6, 0.004e-6);
  EXPECT_NEAR(y.at("phase_deg").get<double>(), -90.0, 1.0);
}

TEST(CompoundCli, PidPlusRcRemovesHarmonicCurrentsButLeavesTheStiffnessForce) {
  const nlohmann::json rep = simulate(repo("config/scenarios/paper_a_rc_200hz.json"), "rc200");
  for (const char* o : kOrders) {
    EXPECT_LT(level(rep, "final", "i_x", o), level(rep, "pid", "i_x", o) - 40.0) << o;
  }
  // k_x x(1x) remains: about 26 dB below PID only (model-check REPORT.md A4: 26.3 dB).
  EXPECT_NEAR(level(rep, "pid", "f_x", "1") - level(rep, "final", "f_x", "1"), 26.3, 1.0);
}

TEST(CompoundCli, WrongNotchPhaseFallsBackToPidAndStaysLevitated) {
  nlohmann::json s = ambd::test::read_shipped_json("config/scenarios/paper_a_compound_200hz.json");
  s["name"] = "wrong_theta";
  s["controller"] = repo("config/controllers/compound_paper_a.json");
  // The paper's theta convention taken as this notch's: -55 + 180 deg.
  s["commands"].push_back({{"t_s", 5.5}, {"command", "set_notch_theta"}, {"theta_deg", 125}});
  const fs::path p = temp_path("wrong_theta_scenario.json");
  std::ofstream(p) << s.dump(2);
  const nlohmann::json rep = simulate(p.string(), "wrong_theta");
  ASSERT_TRUE(rep.at("ok").get<bool>());
  double fallback_t = -1.0;
  for (const auto& e : rep.at("events")) {
    if (e.at("type") == "fallback_to_pid") {
      fallback_t = e.at("t_s").get<double>();
      EXPECT_TRUE(e.at("diverged").get<bool>());
      EXPECT_FALSE(e.at("compensating").get<bool>());
    }
  }
  EXPECT_GT(fallback_t, 6.0);
  EXPECT_LT(fallback_t, 8.0);
  EXPECT_EQ(rep.at("touchdowns").get<int>(), 0);
  // Back on PID: the final window shows PID-only harmonics again.
  EXPECT_NEAR(level(rep, "final", "i_x", "1"), level(rep, "pid", "i_x", "1"), 1.0);
}

// The notch and the RC both model 1x; with a_f close to 1 on the RC's 1x tooth the loop has a
// slowly growing 1x mode at low speed (about 2.6 dB/s at 50 Hz with this controller). The RC's
// own 1x forgetting (rc_forgetting_1x) is what keeps 50 Hz stable: the 1x force must not grow.
TEST(CompoundCli, LowSpeedOneXModeDoesNotGrow) {
  nlohmann::json s = ambd::test::read_shipped_json("config/scenarios/paper_a_compound_200hz.json");
  s["name"] = "compound_50hz";
  s["controller"] = repo("config/controllers/compound_paper_a.json");
  s["speed_profile"] = {
      {{"t_s", 0}, {"hz", 2}}, {{"t_s", 4.0}, {"hz", 2}}, {{"t_s", 5.0}, {"hz", 50}}};
  // REPORT.md A5: the notch phase for PID + notch at 50 Hz.
  s["commands"].push_back({{"t_s", 5.5}, {"command", "set_notch_theta"}, {"theta_deg", -140}});
  s["duration_s"] = 10.0;
  s["windows"] = {{{"name", "pid"}, {"from_s", 5.0}, {"to_s", 6.0}, {"harmonics", {1}}},
                  {{"name", "early"}, {"from_s", 7.0}, {"to_s", 8.0}, {"harmonics", {1}}},
                  {{"name", "late"}, {"from_s", 9.0}, {"to_s", 10.0}, {"harmonics", {1}}}};
  s.erase("window_series");
  const fs::path p = temp_path("compound_50hz_scenario.json");
  std::ofstream(p) << s.dump(2);
  const nlohmann::json rep = simulate(p.string(), "compound_50hz");
  ASSERT_TRUE(rep.at("ok").get<bool>());
  for (const auto& e : rep.at("events")) EXPECT_NE(e.at("type"), "fallback_to_pid");
  const double early = level(rep, "early", "f_x", "1");
  const double late = level(rep, "late", "f_x", "1");
  EXPECT_LE(late, early + 0.5);
  EXPECT_LT(late, level(rep, "pid", "f_x", "1") - 40.0);
}

TEST(CompoundCli, CompensationCommandsNeedACompoundController) {
  nlohmann::json s = ambd::test::read_shipped_json("config/scenarios/paper_a_pid_200hz.json");
  s["commands"].push_back({{"t_s", 1.0}, {"command", "enable_compensation"}});
  const fs::path p = temp_path("pid_with_compensation.json");
  std::ofstream(p) << s.dump(2);
  const CliRun r = run_ambd("simulate " + p.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("kind \"compound\""), std::string::npos) << r.output;
}

}  // namespace
