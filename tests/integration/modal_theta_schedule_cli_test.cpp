// `ambd analyze --harmonic` and `--theta-schedule` on model C (two bearing planes, modal notch)
// through the real binary: per-mode output, the schedule's conical keys, the shipped phases
// inside the stable intervals at 200 Hz, the committed
// config/supervisor/theta_schedule_model_c_compound.json, and the refusal of a 4-axis compound
// controller with one notch per bearing plane.
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {

using ambd::test::CliRun;
using ambd::test::run_ambd;

const std::string kScenario = "config/scenarios/model_c_compound_200hz.json";

const nlohmann::json* point_at(const nlohmann::json& file, double speed_hz) {
  for (const auto& p : file.at("points")) {
    if (std::abs(p.at("speed_hz").get<double>() - speed_hz) < 1e-9) return &p;
  }
  return nullptr;
}

bool inside(const nlohmann::json& interval, double theta_deg) {
  const double from = interval[0].get<double>();
  const double to = interval[1].get<double>();
  const double rel = theta_deg - from;
  return rel - 360.0 * std::floor(rel / 360.0) <= to - from;
}

TEST(ModalThetaScheduleCli, HarmonicConditionsPerMode) {
  const CliRun r =
      run_ambd("analyze " + ambd::test::repo_path(kScenario) + " --harmonic --speed-hz 200");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("translational mode (K_rc"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("conical mode (K_rc"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("theta -100.0 deg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("theta 30.0 deg"), std::string::npos) << r.output;
}

TEST(ModalThetaScheduleCli, WritesBothModesKeysAndTheShippedPhasesAreStableAt200Hz) {
  const auto out = ambd::test::scratch_path("ambd_modal_theta_schedule_cli_test", "schedule.json");
  const CliRun r =
      run_ambd("analyze " + ambd::test::repo_path(kScenario) + " --theta-schedule " + out.string() +
               " --from-hz 100 --to-hz 200 --step-hz 100 --grid-deg 15");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("translational mode:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("conical mode:"), std::string::npos) << r.output;
  const nlohmann::json file = ambd::test::read_json_file(out);
  ASSERT_EQ(file.at("points").size(), 2u);
  const nlohmann::json committed =
      ambd::test::read_shipped_json("config/supervisor/theta_schedule_model_c_compound.json");
  for (const auto& p : file.at("points")) {
    SCOPED_TRACE(p.dump());
    for (const char* prefix : {"", "conical_"}) {
      const std::string k(prefix);
      ASSERT_TRUE(p.contains(k + "theta_deg"));
      ASSERT_TRUE(p.contains(k + "margin_deg"));
      ASSERT_TRUE(p.contains(k + "first_order_deg"));
      ASSERT_TRUE(p.contains(k + "stable_deg"));
      EXPECT_TRUE(inside(p.at(k + "stable_deg"), p.at(k + "theta_deg").get<double>()));
      // The committed file (5 deg grid, 10-300 Hz) says the same.
      const nlohmann::json* c = point_at(committed, p.at("speed_hz").get<double>());
      ASSERT_NE(c, nullptr);
      EXPECT_NEAR(c->at(k + "theta_deg").get<double>(), p.at(k + "theta_deg").get<double>(), 0.5);
      for (int e = 0; e < 2; ++e) {
        EXPECT_NEAR(c->at(k + "stable_deg")[e].get<double>(),
                    p.at(k + "stable_deg")[e].get<double>(), 0.3);
      }
    }
  }
  const nlohmann::json* at200 = point_at(file, 200.0);
  ASSERT_NE(at200, nullptr);
  EXPECT_TRUE(inside(at200->at("stable_deg"), -100.0)) << at200->dump();
  EXPECT_TRUE(inside(at200->at("conical_stable_deg"), 30.0)) << at200->dump();
}

// The committed schedule ends where the conical mode has no stable phase any more (the RC's 2x
// tooth against the conical forward whirl, docs/stability.md): from 245 Hz up.
TEST(ModalThetaScheduleCli, CommittedScheduleEndsWhereTheConicalModeHasNoStablePhase) {
  const nlohmann::json committed =
      ambd::test::read_shipped_json("config/supervisor/theta_schedule_model_c_compound.json");
  const auto& points = committed.at("points");
  ASSERT_FALSE(points.empty());
  EXPECT_DOUBLE_EQ(points.front().at("speed_hz").get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(points.back().at("speed_hz").get<double>(), 240.0);
  // At 250 Hz no conical phase is stable: a schedule of 240 and 250 Hz keeps one point only.
  const auto out = ambd::test::scratch_path("ambd_modal_theta_schedule_cli_test", "end.json");
  const CliRun r = run_ambd("analyze " + ambd::test::repo_path(kScenario) + " --theta-schedule " +
                            out.string() + " --from-hz 240 --to-hz 250 --step-hz 10 --grid-deg 15");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("fewer than two speeds with a stable theta"), std::string::npos)
      << r.output;
}

TEST(ModalThetaScheduleCli, RefusesOneNotchPerBearingPlaneOnFourAxes) {
  nlohmann::json controller =
      ambd::test::read_shipped_json("config/controllers/compound_paper_a_rotor.json");
  controller["notch"]["coordinates"] = "planes";
  controller["notch"].erase("conical_theta_deg");
  nlohmann::json scenario = ambd::test::read_shipped_json(kScenario);
  const auto ctrl = ambd::test::scratch_path("ambd_modal_theta_schedule_cli_test", "planes_c.json");
  const auto scen = ambd::test::scratch_path("ambd_modal_theta_schedule_cli_test", "planes_s.json");
  ambd::test::write_json_file(ctrl, controller);
  scenario["controller"] = ctrl.string();
  scenario["plant"]["params"] = ambd::test::repo_path("config/plants/paper_a_rotor.json");
  ambd::test::write_json_file(scen, scenario);
  const CliRun r = run_ambd("analyze " + scen.string() + " --harmonic --speed-hz 200");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("one notch per bearing plane"), std::string::npos) << r.output;
}

}  // namespace
