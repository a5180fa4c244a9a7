// Herzog's generalized notch filter (the comparison method) through the real `ambd simulate`:
// it reduces every harmonic it targets, in the form the config chooses (1x force-free, 3x/5x
// current-free; or current-free everywhere, which leaves k_x x(1x)), at 200 Hz, and on model
// C's four coupled axes with its 4 x 4 gain matrices.
#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {

namespace fs = std::filesystem;

nlohmann::json simulate(const std::string& scenario, const std::string& tag) {
  const fs::path out = ambd::test::scratch_path("ambd_gnf_cli_test", tag + ".json");
  const ambd::test::CliRun r =
      ambd::test::run_ambd("simulate " + ambd::test::repo_path("config/scenarios/" + scenario) +
                           " --quiet --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return ambd::test::read_json_file(out);
}

const char* const kOrders[] = {"1", "3", "5"};

double level(const nlohmann::json& rep, const std::string& window, const std::string& signal,
             const char* order) {
  return rep.at("windows").at(window).at("harmonics_db").at(signal).at(order).get<double>();
}

// Drop from the PID-only window to the final window, in dB.
double reduction(const nlohmann::json& rep, const std::string& signal, const char* order) {
  return level(rep, "pid", signal, order) - level(rep, "final", signal, order);
}

// End of the first convergence window after which every window is at or below bound, minus
// the switch-on time (6 s in these scenarios).
double held_after(const nlohmann::json& rep, const std::string& signal, const char* order,
                  double bound) {
  std::vector<std::pair<double, double>> s;
  for (const auto& [name, w] : rep.at("windows").items()) {
    if (name.rfind("conv_", 0) == 0) {
      s.emplace_back(w.at("to_s").get<double>(),
                     w.at("harmonics_db").at(signal).at(order).get<double>());
    }
  }
  std::sort(s.begin(), s.end());
  std::size_t j = s.size();
  while (j > 0 && s[j - 1].second <= bound) --j;
  return j < s.size() ? s[j].first - 6.0 : 1e9;
}

void expect_no_fallback(const nlohmann::json& rep) {
  ASSERT_TRUE(rep.at("ok").get<bool>()) << rep.value("reason", "");
  EXPECT_EQ(rep.at("touchdowns").get<int>(), 0);
  for (const auto& e : rep.at("events")) EXPECT_NE(e.at("type"), "fallback_to_pid");
}

TEST(GeneralizedNotchCli, PaperA200HzForceFreeAt1xCurrentFreeAt3xAnd5x) {
  const nlohmann::json rep = simulate("paper_a_gnf_200hz.json", "gnf200");
  expect_no_fallback(rep);
  for (const char* o : kOrders) {
    SCOPED_TRACE(std::string(o) + "x");
    EXPECT_GT(reduction(rep, "f_x", o), 40.0);
    EXPECT_GT(reduction(rep, "f_y", o), 40.0);
    EXPECT_LT(held_after(rep, "f_x", o, level(rep, "pid", "f_x", o) - 40.0), 0.5);
  }
  // 3x and 5x target the current: it goes with the force.
  EXPECT_GT(reduction(rep, "i_x", "3"), 40.0);
  EXPECT_GT(reduction(rep, "i_x", "5"), 40.0);
  // 1x targets the force, so the 1x current is the one that cancels the stiffness force: the
  // rotor spins about its inertial axis, x(1x) = e, i = -(k_x / k_i) e = 2.8e6 * 1.33e-6 / 416
  // = 9 mA = -41 dB re 1 A (PID only: -14.8 dB).
  EXPECT_NEAR(level(rep, "final", "i_x", "1"), -41.0, 1.0);
}

TEST(GeneralizedNotchCli, CurrentFreeFormLeavesTheOneXStiffnessForce) {
  const nlohmann::json rep = simulate("paper_a_gnf_current_200hz.json", "gnf_current");
  expect_no_fallback(rep);
  for (const char* o : kOrders) EXPECT_GT(reduction(rep, "i_x", o), 60.0) << o;
  // k_x x(1x) is left: the PID + RC limit, about 26 dB below PID only (model-check A4: 26.3).
  EXPECT_NEAR(reduction(rep, "f_x", "1"), 26.3, 1.0);
}

TEST(GeneralizedNotchCli, ModelCFourCoupledAxes) {
  const nlohmann::json rep = simulate("model_c_gnf_200hz.json", "gnf_model_c");
  expect_no_fallback(rep);
  for (const char* ax : {"xA", "yA", "xB", "yB"}) {
    for (const char* o : kOrders) {
      EXPECT_GT(reduction(rep, std::string("f_") + ax, o), 40.0) << ax << " " << o << "x";
    }
  }
}

// The gain matrices follow the speed: through a 50 -> 300 Hz ramp at 20 Hz/s every force
// harmonic stays at least 30 dB below PID only in the same window (the ramp goal).
TEST(GeneralizedNotchCli, SpeedRampStaysThirtyDbBelowPidOnly) {
  const nlohmann::json gnf = simulate("paper_a_gnf_ramp_50_300hz.json", "gnf_ramp");
  const nlohmann::json pid = simulate("paper_a_pid_ramp_50_300hz.json", "pid_ramp");
  expect_no_fallback(gnf);
  std::size_t windows = 0;
  for (const auto& [name, w] : gnf.at("windows").items()) {
    if (name.rfind("conv_", 0) != 0) continue;
    ++windows;
    for (const char* o : kOrders) {
      const double below =
          pid.at("windows").at(name).at("harmonics_db").at("f_x").at(o).get<double>() -
          w.at("harmonics_db").at("f_x").at(o).get<double>();
      EXPECT_GT(below, 30.0) << name << " " << o << "x";
    }
  }
  EXPECT_GT(windows, 100u);
}

// T_h is the exact inverse of the sampled loop's response, so a phase error theta added to it
// (set_notch_theta) keeps every mode converging while |theta| < 90 deg and makes them grow past
// it: at 80 deg the 1x force still goes 40 dB down, at 100 deg the health limit trips and the
// controller falls back to PID without a touchdown.
TEST(GeneralizedNotchCli, PhaseErrorBelowNinetyDegConvergesAboveFallsBackToPid) {
  nlohmann::json s = ambd::test::read_shipped_json("config/scenarios/paper_a_gnf_200hz.json");
  s["controller"] = ambd::test::repo_path("config/controllers/generalized_notch_paper_a.json");
  for (const double theta_deg : {80.0, 100.0}) {
    SCOPED_TRACE(theta_deg);
    nlohmann::json t = s;
    t["commands"].push_back(
        {{"t_s", 5.5}, {"command", "set_notch_theta"}, {"theta_deg", theta_deg}});
    const std::string tag = "gnf_theta_" + std::to_string(static_cast<int>(theta_deg));
    const fs::path scenario = ambd::test::scratch_path("ambd_gnf_cli_test", tag + "_scenario.json");
    ambd::test::write_json_file(scenario, t);
    const fs::path out = ambd::test::scratch_path("ambd_gnf_cli_test", tag + ".json");
    const ambd::test::CliRun r =
        ambd::test::run_ambd("simulate " + scenario.string() + " --quiet --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json rep = ambd::test::read_json_file(out);
    ASSERT_TRUE(rep.at("ok").get<bool>());
    EXPECT_EQ(rep.at("touchdowns").get<int>(), 0);
    bool fell_back = false;
    for (const auto& e : rep.at("events"))
      fell_back = fell_back || e.at("type") == "fallback_to_pid";
    if (theta_deg < 90.0) {
      EXPECT_FALSE(fell_back);
      EXPECT_GT(reduction(rep, "f_x", "1"), 40.0);
    } else {
      EXPECT_TRUE(fell_back);
      EXPECT_NEAR(reduction(rep, "f_x", "1"), 0.0, 1.0);  // PID only again
    }
  }
}

}  // namespace
