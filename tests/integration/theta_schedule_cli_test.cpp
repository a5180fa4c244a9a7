// `ambd analyze --theta-schedule` and `--harmonic` through the real binary: the schedule it
// writes for the shipped compound controller, and the committed
// config/supervisor/theta_schedule_paper_a_compound.json it was generated into.
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {

using ambd::test::CliRun;
using ambd::test::run_ambd;

const nlohmann::json* point_at(const nlohmann::json& file, double speed_hz) {
  for (const auto& p : file.at("points")) {
    if (std::abs(p.at("speed_hz").get<double>() - speed_hz) < 1e-9) return &p;
  }
  return nullptr;
}

TEST(ThetaScheduleCli, WritesTheScheduleOfTheCompoundController) {
  const auto out = ambd::test::scratch_path("ambd_theta_schedule_cli_test", "schedule.json");
  const CliRun r =
      run_ambd("analyze " + ambd::test::repo_path("config/scenarios/paper_a_compound_200hz.json") +
               " --theta-schedule " + out.string() +
               " --from-hz 100 --to-hz 300 --step-hz 100 --grid-deg 15");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("stable theta (eigenvalues)"), std::string::npos) << r.output;
  const nlohmann::json file = ambd::test::read_json_file(out);
  ASSERT_EQ(file.at("points").size(), 3u);
  const nlohmann::json committed =
      ambd::test::read_shipped_json("config/supervisor/theta_schedule_paper_a_compound.json");
  double previous = NAN;
  for (const auto& p : file.at("points")) {
    const double theta = p.at("theta_deg").get<double>();
    const auto stable = p.at("stable_deg");
    SCOPED_TRACE(p.dump());
    EXPECT_GT(theta, stable[0].get<double>());
    EXPECT_LT(theta, stable[1].get<double>());
    EXPECT_GT(p.at("margin_deg").get<double>(), 60.0);
    if (std::isfinite(previous)) {
      EXPECT_LT(std::abs(theta - previous), 180.0);
    }
    previous = theta;
    // The committed file (5 deg grid, 10-300 Hz) says the same.
    const nlohmann::json* c = point_at(committed, p.at("speed_hz").get<double>());
    ASSERT_NE(c, nullptr);
    EXPECT_NEAR(c->at("theta_deg").get<double>(), theta, 0.5);
    EXPECT_NEAR(c->at("stable_deg")[0].get<double>(), stable[0].get<double>(), 0.3);
    EXPECT_NEAR(c->at("stable_deg")[1].get<double>(), stable[1].get<double>(), 0.3);
  }
}

TEST(ThetaScheduleCli, CommittedScheduleCoversTenToThreeHundredHz) {
  const nlohmann::json committed =
      ambd::test::read_shipped_json("config/supervisor/theta_schedule_paper_a_compound.json");
  const auto& points = committed.at("points");
  ASSERT_EQ(points.size(), 59u);
  EXPECT_DOUBLE_EQ(points.front().at("speed_hz").get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(points.back().at("speed_hz").get<double>(), 300.0);
  // Near 140 Hz neither of the paper's two values (here 10 and 180 deg) is inside.
  const nlohmann::json* p = point_at(committed, 140.0);
  ASSERT_NE(p, nullptr);
  const double from = p->at("stable_deg")[0].get<double>();
  const double to = p->at("stable_deg")[1].get<double>();
  for (double paper_here : {10.0, 180.0, -180.0, 190.0, -350.0}) {
    EXPECT_FALSE(paper_here > from && paper_here < to) << paper_here;
  }
}

TEST(ThetaScheduleCli, HarmonicMarginsAndRefusals) {
  const CliRun r =
      run_ambd("analyze " + ambd::test::repo_path("config/scenarios/paper_a_compound_200hz.json") +
               " --harmonic --speed-hz 200");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(31) ok"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("N1 satisfying (31)"), std::string::npos) << r.output;
  // A PID-only scenario has no notch or RC to analyse.
  const CliRun pid =
      run_ambd("analyze " + ambd::test::repo_path("config/scenarios/paper_a_pid_200hz.json") +
               " --harmonic");
  EXPECT_EQ(pid.exit_code, 2) << pid.output;
  EXPECT_NE(pid.output.find("compound controller"), std::string::npos) << pid.output;
}

// The nonlinear simulator agrees with the eigenvalue edges: at 200 Hz the shipped controller
// converges with theta 10 deg inside either edge of the committed stable interval and falls back
// to PID (notch divergence) 10 deg outside it.
TEST(ThetaScheduleCli, SimulatorAgreesWithTheEigenvalueEdgesAt200Hz) {
  const nlohmann::json committed =
      ambd::test::read_shipped_json("config/supervisor/theta_schedule_paper_a_compound.json");
  const nlohmann::json* p = point_at(committed, 200.0);
  ASSERT_NE(p, nullptr);
  const double from = p->at("stable_deg")[0].get<double>();
  const double to = p->at("stable_deg")[1].get<double>();
  nlohmann::json controller =
      ambd::test::read_shipped_json("config/controllers/compound_paper_a.json");
  nlohmann::json scenario =
      ambd::test::read_shipped_json("config/scenarios/paper_a_compound_200hz.json");
  const struct {
    double theta_deg;
    bool stable;
  } cases[] = {{from + 10.0, true}, {to - 10.0, true}, {from - 10.0, false}, {to + 10.0, false}};
  int n = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.theta_deg);
    const std::string tag = "edge" + std::to_string(n++);
    const auto ctrl = ambd::test::scratch_path("ambd_theta_schedule_cli_test", tag + "_c.json");
    const auto scen = ambd::test::scratch_path("ambd_theta_schedule_cli_test", tag + "_s.json");
    const auto rep = ambd::test::scratch_path("ambd_theta_schedule_cli_test", tag + "_r.json");
    controller["notch"]["theta_deg"] = c.theta_deg;
    ambd::test::write_json_file(ctrl, controller);
    scenario["controller"] = ctrl.string();
    ambd::test::write_json_file(scen, scenario);
    const CliRun r = run_ambd("simulate " + scen.string() + " --quiet --out " + rep.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    bool fell_back = false;
    const nlohmann::json report = ambd::test::read_json_file(rep);
    for (const auto& e : report.at("events")) {
      if (e.value("type", "") == "fallback_to_pid") fell_back = true;
    }
    EXPECT_EQ(fell_back, !c.stable);
  }
}

}  // namespace
