// GET /api/v1/supervisor's body (web/supervisor_json.hpp): the states and every row of the
// transition table Supervisor::update() walks, in its order, and the theta schedule with the
// stable band its file records (the dashboard's state diagram and speed-theta plot).
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "daemon/config/json_reader.hpp"
#include "daemon/config/supervisor_config.hpp"
#include "supervisor/transition_table.hpp"
#include "tests/repo_path.hpp"
#include "web/supervisor_json.hpp"

namespace {

using namespace ambd;

TEST(WebSupervisorJson, IsTheTransitionTableRowByRow) {
  const auto j = web::supervisor_json({});
  ASSERT_EQ(j.at("states").size(), supervisor::kStateCount);
  EXPECT_EQ(j.at("states").at(0), "idle");
  EXPECT_EQ(j.at("states").at(7), "faulted");
  ASSERT_EQ(j.at("transitions").size(), supervisor::kTransitions.size());
  for (std::size_t i = 0; i < supervisor::kTransitions.size(); ++i) {
    const auto& t = supervisor::kTransitions[i];
    const auto& row = j.at("transitions").at(i);
    EXPECT_EQ(row.at("from"), supervisor::to_string(t.from)) << i;
    EXPECT_EQ(row.at("event"), supervisor::to_string(t.event)) << i;
    EXPECT_EQ(row.at("guard"), supervisor::to_string(t.guard)) << i;
    EXPECT_EQ(row.at("to"), supervisor::to_string(t.to)) << i;
    EXPECT_EQ(row.at("action"), supervisor::to_string(t.action)) << i;
  }
  EXPECT_TRUE(j.at("theta_schedule").empty());
}

TEST(WebSupervisorJson, CarriesTheScheduleFileStableBand) {
  const std::string file =
      test::repo_path("config/supervisor/theta_schedule_paper_a_compound.json");
  const config::JsonSource source = config::load_json_file(file);
  config::ObjectReader root(source, source.root, "");
  const auto points = config::read_theta_schedule(root.array("points"));
  const auto j = web::supervisor_json(points);
  const auto& raw = source.root.at("points");
  ASSERT_EQ(j.at("theta_schedule").size(), raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const auto& p = j.at("theta_schedule").at(i);
    EXPECT_DOUBLE_EQ(p.at("speed_hz").get<double>(), raw[i].at("speed_hz").get<double>());
    EXPECT_NEAR(p.at("theta_deg").get<double>(), raw[i].at("theta_deg").get<double>(), 1e-9);
    ASSERT_TRUE(p.contains("stable_deg")) << i;
    EXPECT_NEAR(p.at("stable_deg").at(0).get<double>(), raw[i].at("stable_deg").at(0).get<double>(),
                1e-9);
    EXPECT_NEAR(p.at("stable_deg").at(1).get<double>(), raw[i].at("stable_deg").at(1).get<double>(),
                1e-9);
  }
  // A schedule without the analysis has no band to show.
  supervisor::SchedulePoint bare;
  bare.speed_hz = 10.0;
  bare.theta_rad = -std::numbers::pi / 2;
  const auto b = web::supervisor_json(std::vector<supervisor::SchedulePoint>{bare, bare});
  EXPECT_FALSE(b.at("theta_schedule").at(0).contains("stable_deg"));
  EXPECT_NEAR(b.at("theta_schedule").at(0).at("theta_deg").get<double>(), -90.0, 1e-12);
}

}  // namespace
