// The compound controller on plants with k_x and k_i 20 % off its design values, through the
// real `ambd simulate`: without identification the stiffness compensation leaves
// (k_x - k_i (k_x/k_i)_design) x(1x) of the synchronous force (the ratio's error); with
// identify_stiffness under the PID the controller measures both stiffnesses (within 1 %, 3 % with
// sensor noise), adopts them, and every force harmonic ends 40 dB below PID only, within 3 dB of
// its final level 0.5 s after switching on, in all four sign combinations.
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "harmonic_report.hpp"

namespace {

namespace fs = std::filesystem;

using ambd::test::held_after;
using ambd::test::kForceOrders;
using ambd::test::level;
using ambd::test::series;

constexpr double kDesignKx = 2.8e6;
constexpr double kDesignKi = 416.0;
constexpr double kEccentricity_m = 1.33e-6;  // config/plants/paper_a.json

fs::path temp_path(const std::string& name) {
  return ambd::test::scratch_path("ambd_stiffness_identification_cli_test", name);
}

nlohmann::json simulate(const std::string& name) {
  const fs::path out = temp_path(name + ".report.json");
  const ambd::test::CliRun r = ambd::test::run_ambd(
      "simulate " + ambd::test::repo_path("config/scenarios/" + name + ".json") +
      " --quiet --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return ambd::test::read_json_file(out);
}

nlohmann::json scenario(const std::string& name) {
  return ambd::test::read_shipped_json("config/scenarios/" + name + ".json");
}

const nlohmann::json* identified_event(const nlohmann::json& rep) {
  for (const auto& e : rep.at("events")) {
    if (e.at("type") == "stiffness_identified") return &e;
  }
  return nullptr;
}

// Each axis's estimate within `tolerance` of the plant's overrides, and adopted.
void expect_identified(const nlohmann::json& rep, const nlohmann::json& plant_overrides,
                       double tolerance) {
  const nlohmann::json* e = identified_event(rep);
  ASSERT_NE(e, nullptr);
  const double k_x = plant_overrides.at("k_x").get<double>();
  const double k_i = plant_overrides.at("k_i").get<double>();
  ASSERT_EQ(e->at("axes").size(), 2u);
  for (const auto& a : e->at("axes")) {
    EXPECT_TRUE(a.at("valid").get<bool>());
    EXPECT_TRUE(a.at("adopted").get<bool>());
    EXPECT_NEAR(a.at("k_x_N_m").get<double>() / k_x, 1.0, tolerance) << a.dump();
    EXPECT_NEAR(a.at("k_i_N_A").get<double>() / k_i, 1.0, tolerance) << a.dump();
  }
}

class OffDesignPlant : public testing::TestWithParam<const char*> {};

TEST_P(OffDesignPlant, IdentifiedStiffnessMeetsTheGoal) {
  const std::string name = GetParam();
  const nlohmann::json rep = simulate(name);
  ASSERT_TRUE(rep.at("ok").get<bool>());
  EXPECT_EQ(rep.at("touchdowns").get<int>(), 0);
  expect_identified(rep, scenario(name).at("plant").at("overrides"), 0.01);
  const double t_on = ambd::test::enable_time(rep);
  ASSERT_GT(t_on, 0.0);
  for (const char* o : kForceOrders) {
    SCOPED_TRACE(name + ": force " + o + "x");
    const double pid = level(rep, "pid", "f_x", o);
    EXPECT_LT(level(rep, "final", "f_x", o), pid - 40.0);
    EXPECT_LT(level(rep, "final", "f_y", o), level(rep, "pid", "f_y", o) - 40.0);
    const auto s = series(rep, "f_x", o);
    ASSERT_GT(s.size(), 10u);
    EXPECT_LE(held_after(s, ambd::test::settle_bound_db(s)) - t_on, 0.5 + 1e-9);
    EXPECT_LE(held_after(s, pid - 40.0) - t_on, 0.5 + 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(StiffnessIdentificationCli, OffDesignPlant,
                         testing::Values("paper_a_compound_200hz_plant_plus20",
                                         "paper_a_compound_200hz_kx_plus20",
                                         "paper_a_compound_200hz_kx_plus20_ki_minus20",
                                         "paper_a_compound_200hz_kx_minus20_ki_plus20",
                                         "paper_a_compound_200hz_plant_minus20"));

// Sensor noise on (1 s windows): the estimate within 3 %, the final levels 40 dB below PID.
TEST(StiffnessIdentificationCli, WithSensorNoiseTheGoalHolds) {
  for (const char* name : {"paper_a_compound_200hz_kx_plus20_ki_minus20_noise",
                           "paper_a_compound_200hz_kx_minus20_ki_plus20_noise"}) {
    SCOPED_TRACE(name);
    const nlohmann::json rep = simulate(name);
    ASSERT_TRUE(rep.at("ok").get<bool>());
    expect_identified(rep, scenario(name).at("plant").at("overrides"), 0.03);
    for (const char* o : kForceOrders) {
      EXPECT_LT(level(rep, "final", "f_x", o), level(rep, "pid", "f_x", o) - 40.0) << o;
    }
  }
}

// The cause: with the design values the 1x force left is the ratio's error times the
// synchronous displacement, (k_x - k_i (k_x/k_i)_design) e, e the unbalance eccentricity (the
// rotor spins about its inertial axis once the notch makes the PID blind at 1x).
TEST(StiffnessIdentificationCli, WithoutIdentificationTheRatioErrorIsLeft) {
  const std::string name = "paper_a_compound_200hz_kx_plus20_ki_minus20_design_values";
  const nlohmann::json rep = simulate(name);
  ASSERT_TRUE(rep.at("ok").get<bool>());
  EXPECT_EQ(identified_event(rep), nullptr);
  const nlohmann::json overrides = scenario(name).at("plant").at("overrides");
  const double k_x = overrides.at("k_x").get<double>();
  const double k_i = overrides.at("k_i").get<double>();
  const double left_N = std::abs(k_x - k_i * kDesignKx / kDesignKi) * kEccentricity_m;
  EXPECT_NEAR(level(rep, "final", "f_x", "1"), 20.0 * std::log10(left_N), 0.5);
  EXPECT_GT(level(rep, "final", "f_x", "1"), level(rep, "pid", "f_x", "1") - 40.0);
}

TEST(StiffnessIdentificationCli, TheCommandIsChecked) {
  nlohmann::json pid = scenario("paper_a_pid_200hz");
  pid["commands"].push_back({{"t_s", 1.0}, {"command", "identify_stiffness"}});
  const fs::path p1 = temp_path("pid_identify.json");
  ambd::test::write_json_file(p1, pid);
  const ambd::test::CliRun r1 = ambd::test::run_ambd("simulate " + p1.string());
  EXPECT_EQ(r1.exit_code, 2);
  EXPECT_NE(r1.output.find("stiffness identification"), std::string::npos) << r1.output;

  nlohmann::json close = scenario("paper_a_compound_200hz_kx_plus20");
  for (auto& c : close["commands"]) {
    if (c.at("command") == "identify_stiffness") c["frequencies_hz"] = {23, 25};
  }
  const fs::path p2 = temp_path("close_frequencies.json");
  ambd::test::write_json_file(p2, close);
  const ambd::test::CliRun r2 = ambd::test::run_ambd("simulate " + p2.string());
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_NE(r2.output.find("2 window bins apart"), std::string::npos) << r2.output;
}

}  // namespace
