// The committed compound-controller theta schedule (config/supervisor/
// theta_schedule_paper_a_compound.json, written by `ambd analyze --theta-schedule`): the
// supervisor's reader takes it with its analysis fields, refuses malformed ones, and its points
// are what the eigenvalue scan gives.
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "control/design/harmonic_stability.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/supervisor_config.hpp"
#include "daemon/sim/harmonic_analysis.hpp"
#include "daemon/sim/scenario.hpp"
#include "tests/repo_path.hpp"

namespace ambd {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::vector<supervisor::SchedulePoint> read(const config::JsonSource& src) {
  config::ObjectReader root(src, src.root, "");
  (void)root.string("description");
  (void)root.string("source");
  auto points = config::read_theta_schedule(root.array("points"));
  root.finish();
  return points;
}

std::vector<supervisor::SchedulePoint> committed() {
  return read(config::load_json_file(
      ambd::test::repo_path("config/supervisor/theta_schedule_paper_a_compound.json")));
}

std::vector<supervisor::SchedulePoint> parse(const std::string& points) {
  return read(config::parse_json(R"({"description": "", "source": "", "points": [)" + points + "]}",
                                 "test.json"));
}

TEST(ThetaScheduleCompoundFile, ReaderTakesTheAnalysisFields) {
  const auto points = committed();
  ASSERT_EQ(points.size(), 59u);
  EXPECT_DOUBLE_EQ(points.front().speed_hz, 10.0);
  EXPECT_DOUBLE_EQ(points.back().speed_hz, 300.0);
  const auto ok = parse(
      R"({"speed_hz": 100, "theta_deg": -100, "margin_deg": 80, "stable_deg": [-180, -20],
          "first_order_deg": [-190, -10]},
         {"speed_hz": 200, "theta_deg": -60})");
  EXPECT_EQ(ok.size(), 2u);
  EXPECT_FALSE(ok[0].has_conical);
  // A modal notch's schedule: the conical phase with its own analysis fields.
  const auto modal = parse(
      R"({"speed_hz": 100, "theta_deg": -100, "conical_theta_deg": 40, "conical_margin_deg": 70,
          "conical_stable_deg": [-30, 110], "conical_first_order_deg": [-40, 140]},
         {"speed_hz": 200, "theta_deg": -60, "conical_theta_deg": 30})");
  ASSERT_EQ(modal.size(), 2u);
  EXPECT_TRUE(modal[1].has_conical);
  EXPECT_NEAR(modal[0].conical_theta_rad, 40.0 / kRadToDeg, 1e-12);
}

TEST(ThetaScheduleCompoundFile, ReaderRefusesMalformedAnalysisFields) {
  const std::string second = R"(, {"speed_hz": 200, "theta_deg": -60})";
  const char* bad[] = {
      R"({"speed_hz": 100, "theta_deg": -100, "stable_deg": [-50, 10]})",   // theta outside
      R"({"speed_hz": 100, "theta_deg": -100, "stable_deg": [10, -150]})",  // from > to
      R"({"speed_hz": 100, "theta_deg": -100, "stable_deg": [-150]})",      // not a pair
      R"({"speed_hz": 100, "theta_deg": -100, "margin_deg": -1})",          // negative margin
      R"({"speed_hz": 100, "theta_deg": -100, "stable_deg": [-400, 0]})",   // over a turn
      R"({"speed_hz": 100, "theta_deg": -100, "stable_width": 30})",        // unknown key
      R"({"speed_hz": 100, "theta_deg": -100, "conical_theta_deg": 0,
          "conical_stable_deg": [10, 90]})",  // conical theta outside its interval
      R"({"speed_hz": 100, "theta_deg": -100, "conical_margin_deg": 3})",  // no conical theta
  };
  for (const char* b : bad) {
    EXPECT_THROW((void)parse(std::string(b) + second), config::ConfigError) << b;
  }
}

TEST(ThetaScheduleCompoundFile, PointsAreTheEigenvalueScan) {
  const daemon::HarmonicModel m = daemon::harmonic_model(
      sim::load_scenario(ambd::test::repo_path("config/scenarios/paper_a_compound_200hz.json")));
  const auto points = committed();
  control::ThetaScanOptions o;
  o.grid_deg = 10.0;
  for (const auto& p : points) {
    if (p.speed_hz != 50.0 && p.speed_hz != 200.0) continue;
    const control::ThetaStability t = control::theta_stability(m.plant, m.design, p.speed_hz, o);
    ASSERT_TRUE(t.found);
    EXPECT_NEAR(control::wrap_deg(p.theta_rad * kRadToDeg - t.theta_deg), 0.0, 0.3) << p.speed_hz;
  }
}

// The schedule of the controller with the RC's low-frequency shelf (compound_paper_a_rc_boost.json,
// computed on paper_a_compound_rc_boost_200hz.json): a stable interval at every 5 Hz from 10 to
// 300 Hz, and its points are that controller's eigenvalue scan.
TEST(ThetaScheduleCompoundFile, BoostedScheduleCoversTenToThreeHundredHertz) {
  const auto points = read(config::load_json_file(
      ambd::test::repo_path("config/supervisor/theta_schedule_paper_a_compound_rc_boost.json")));
  ASSERT_EQ(points.size(), 59u);
  EXPECT_DOUBLE_EQ(points.front().speed_hz, 10.0);
  EXPECT_DOUBLE_EQ(points.back().speed_hz, 300.0);
  const daemon::HarmonicModel m = daemon::harmonic_model(sim::load_scenario(
      ambd::test::repo_path("config/scenarios/paper_a_compound_rc_boost_200hz.json")));
  EXPECT_NE(m.design.rc_params.low_boost, 1.0);
  control::ThetaScanOptions o;
  o.grid_deg = 10.0;
  for (const auto& p : points) {
    if (p.speed_hz != 50.0) continue;
    const control::ThetaStability t = control::theta_stability(m.plant, m.design, p.speed_hz, o);
    ASSERT_TRUE(t.found);
    EXPECT_GT(t.margin_deg, 60.0);
    EXPECT_NEAR(control::wrap_deg(p.theta_rad * kRadToDeg - t.theta_deg), 0.0, 0.3) << p.speed_hz;
  }
}

}  // namespace
}  // namespace ambd
