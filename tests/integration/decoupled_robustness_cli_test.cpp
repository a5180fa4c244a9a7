// Paper B's decoupling goal through `ambd simulate`, as tools/paper_b_table.py checks it: the
// controllers designed on the nominal model, the plant with +-10 % on the PM coercivity, the air
// gap, the coil inductance and the passive stiffness in all 16 sign combinations. The y
// cross-talk of the 40 um x step and of the 18 um x sine must stay within 5 % of the PID's on
// the same plant, with sensor noise, for the inverse + LQR and for it with the disturbance
// observer.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace ambd::test {
namespace {

constexpr const char* kDir = "ambd_decoupled_cli_test";

// The largest |y_true - (its mean before the x command)| after it [m].
double y_excursion_m(const nlohmann::json& report) {
  const nlohmann::json* before = nullptr;
  const nlohmann::json* after = nullptr;
  for (const auto& [name, w] : report.at("windows").items()) {
    (name.rfind("before", 0) == 0 ? before : after) = &w;
  }
  const double base = before->at("mean").at("y_true").get<double>();
  return std::max(after->at("max").at("y_true").get<double>() - base,
                  base - after->at("min").at("y_true").get<double>());
}

nlohmann::json simulate(const std::string& scenario, const std::string& controller,
                        const nlohmann::json& overrides, const std::string& tag) {
  nlohmann::json s = read_shipped_json(scenario);
  s["controller"] = repo_path(controller);
  if (!overrides.is_null()) s["plant"]["overrides"] = overrides;
  const auto in = scratch_path(kDir, tag + ".json");
  const auto out = scratch_path(kDir, tag + ".report.json");
  write_json_file(in, s);
  const CliRun r = run_ambd("simulate " + in.string() + " --quiet --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json rep = read_json_file(out);
  EXPECT_TRUE(rep.at("ok").get<bool>()) << tag;
  return rep;
}

// k_x(0, 0) = (F G)^2 / (4 mu0 A X0) of the nominal file; the nominal k_pr is 0, so its +-10 %
// is taken of this.
nlohmann::json perturbation(int signs) {
  const nlohmann::json p = read_shipped_json("config/plants/paper_b.json").at("params");
  auto v = [&](const char* k) { return p.at(k).at("value").get<double>(); };
  const double f = v("H_c") * v("h_pm");
  const double g = v("mu0") * v("mu_r") * v("A_pm") / v("h_pm");
  const double kx = f * g * f * g / (4 * v("mu0") * v("A") * v("X0"));
  auto sign = [&](int bit) { return (signs >> bit) & 1 ? 1.0 : -1.0; };
  return {{"H_c", v("H_c") * (1 + 0.1 * sign(3))},
          {"X0", v("X0") * (1 + 0.1 * sign(2))},
          {"L", v("L") * (1 + 0.1 * sign(1))},
          {"k_pr", v("k_pr") + 0.1 * sign(0) * kx}};
}

void expect_goal(const std::string& scenario, const std::string& tag) {
  const std::vector<std::string> decoupled = {"config/controllers/decoupled_lqr_paper_b.json",
                                              "config/controllers/decoupled_lqr_dob_paper_b.json"};
  std::vector<double> worst(decoupled.size(), 0.0);
  for (int signs = 0; signs < 16; ++signs) {
    const nlohmann::json o = perturbation(signs);
    const double pid =
        y_excursion_m(simulate(scenario, "config/controllers/pid_paper_b.json", o, tag + "_pid"));
    ASSERT_GT(pid, 1e-6) << "the PID shows its cross-talk on every plant";
    for (std::size_t c = 0; c < decoupled.size(); ++c) {
      const double dec = y_excursion_m(simulate(scenario, decoupled[c], o, tag + "_dec"));
      worst[c] = std::max(worst[c], dec / pid);
      EXPECT_LE(dec, 0.05 * pid) << decoupled[c] << " perturbation " << o.dump();
    }
  }
  ::testing::Test::RecordProperty("worst_inverse_lqr_percent", std::to_string(100 * worst[0]));
  ::testing::Test::RecordProperty("worst_with_dob_percent", std::to_string(100 * worst[1]));
}

TEST(DecoupledRobustnessCli, FortyMicronStepCrossTalkWithinFivePercentOfPid) {
  expect_goal("config/scenarios/paper_b_pid_step_40um.json", "step40");
}

TEST(DecoupledRobustnessCli, EighteenMicronSineCrossTalkWithinFivePercentOfPid) {
  expect_goal("config/scenarios/paper_b_pid_sine_18um.json", "sine18");
}

// The nominal plant through the shipped decoupled scenarios: on target, no contact, and the
// report's step-response figures are there.
TEST(DecoupledRobustnessCli, ShippedDecoupledScenariosRun) {
  for (const char* s : {"config/scenarios/paper_b_decoupled_step_20um.json",
                        "config/scenarios/paper_b_decoupled_step_40um.json",
                        "config/scenarios/paper_b_decoupled_sine_18um.json"}) {
    const auto out = scratch_path(kDir, "shipped.report.json");
    const CliRun r = run_ambd("simulate " + repo_path(s) + " --quiet --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json rep = read_json_file(out);
    EXPECT_EQ(rep.at("touchdowns").get<int>(), 0) << s;
    EXPECT_LT(y_excursion_m(rep), 0.2e-6) << s;
    if (rep.at("windows").contains("after_step")) {
      const auto& sr = rep.at("windows").at("after_step").at("step_response");
      EXPECT_NEAR(sr.at("steady_state_error").get<double>(), 0.0, 0.005) << s;
      EXPECT_LT(sr.at("settling_time_s").get<double>(), 0.03) << s;
      EXPECT_LT(sr.at("overshoot").get<double>(), 0.02) << s;
    }
  }
}

// The controller models the loop's computation delay; a scenario with another one is refused.
TEST(DecoupledRobustnessCli, DelayMismatchIsRefused) {
  nlohmann::json s = read_shipped_json("config/scenarios/paper_b_decoupled_step_20um.json");
  s["computation_delay_samples"] = 2;
  const auto in = scratch_path(kDir, "delay_mismatch.json");
  write_json_file(in, s);
  const CliRun r = run_ambd("simulate " + in.string() + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("delay_samples (1) must equal computation_delay_samples (2)"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace ambd::test
