// The loop figures recorded in the controller files are the ones the code computes (so the
// files stay true), and the code's figures agree with the independent reading of the papers
// (shared/reference/model-check: amb000_loop.txt for paper A, amb001_model.txt for paper B).
#include "daemon/sim/loop_design.hpp"

#include <gtest/gtest.h>

#include "daemon/config/json_reader.hpp"
#include "tests/repo_path.hpp"

namespace ambd::daemon {
namespace {

struct Case {
  const char* scenario;
  const char* controller_file;
};

void expect_recorded_figures_match(const Case& c) {
  const sim::Scenario s = sim::load_scenario(ambd::test::repo_path(c.scenario));
  const auto loops = analyze_loops(s, 0.0);
  const config::JsonSource file = config::load_json_file(ambd::test::repo_path(c.controller_file));
  const nlohmann::json& recorded = file.root.at("loop_figures");
  for (const auto& l : loops) {
    SCOPED_TRACE(std::string(c.scenario) + " axis " + l.axis);
    // Recorded to the printed precision of `ambd analyze`.
    EXPECT_NEAR(l.figures.crossover_hz, recorded.at("crossover_hz").get<double>(), 0.05);
    EXPECT_NEAR(l.figures.phase_margin_deg, recorded.at("phase_margin_deg").get<double>(), 0.05);
    EXPECT_NEAR(l.figures.peak_sensitivity_db, recorded.at("peak_sensitivity_db").get<double>(),
                0.005);
    EXPECT_EQ(std::string(control::to_string(l.figures.sensitivity_zone)),
              recorded.at("iso_14839_3_zone").get<std::string>());
  }
}

TEST(LoopDesign, PaperAPidFiguresAreTheRecordedOnes) {
  expect_recorded_figures_match(
      {"config/scenarios/levitation_pid.json", "config/controllers/pid_paper_a.json"});
}

TEST(LoopDesign, PaperAPidForCanFdFiguresAreTheRecordedOnes) {
  expect_recorded_figures_match({"config/scenarios/levitation_pid_can_fd_4khz.json",
                                 "config/controllers/pid_paper_a_can_fd_4khz.json"});
}

TEST(LoopDesign, PaperBPidFiguresAreTheRecordedOnes) {
  expect_recorded_figures_match(
      {"config/scenarios/paper_b_pid_step_20um.json", "config/controllers/pid_paper_b.json"});
}

TEST(LoopDesign, PaperAPidMatchesTheReferenceModel) {
  const sim::Scenario s =
      sim::load_scenario(ambd::test::repo_path("config/scenarios/levitation_pid.json"));
  for (const auto& l : analyze_loops(s, 0.0)) {
    // model-check/amb000_loop.txt: crossover 1075 rad/s, PM 39.8 deg, peak |S| 1.73 at
    // 1643 rad/s, gain margins -12.7 dB (9.4 Hz) and +12.5 dB (549 Hz).
    EXPECT_NEAR(l.figures.crossover_rad_s, 1075.0, 1.0);
    EXPECT_NEAR(l.figures.phase_margin_deg, 39.8, 0.1);
    EXPECT_NEAR(l.figures.peak_sensitivity, 1.73, 0.005);
    EXPECT_NEAR(l.figures.peak_sensitivity_rad_s, 1643.0, 10.0);
    ASSERT_TRUE(l.figures.lower_gain_margin.has_value());
    ASSERT_TRUE(l.figures.upper_gain_margin.has_value());
    EXPECT_NEAR(l.figures.lower_gain_margin->db, -12.7, 0.1);
    EXPECT_NEAR(l.figures.upper_gain_margin->db, 12.5, 0.1);
  }
}

TEST(LoopDesign, PaperBPidMatchesTheReferenceModel) {
  const sim::Scenario s =
      sim::load_scenario(ambd::test::repo_path("config/scenarios/paper_b_pid_step_20um.json"));
  for (const auto& l : analyze_loops(s, 0.0)) {
    SCOPED_TRACE(l.axis);
    // model-check/amb001_model.txt, ideal reading, m = 20 kg, k_s 6.81 V/mm (the controller
    // file's 6.8): crossover 542 rad/s, PM 33.6 deg, Ms 6.3 dB, printed to those digits. It
    // takes the PID continuous and the 150 us of ZOH and computation delay as e^{-s tau}; here
    // the PID is sampled by backward Euler, whose derivative lags by w Ts / 2 = 1.6 deg at
    // the crossover: the phase margin may be that much lower, and the peak |S| with it.
    EXPECT_NEAR(l.figures.crossover_rad_s, 542.0, 0.01 * 542.0);
    EXPECT_LE(l.figures.phase_margin_deg, 33.6 + 0.05);
    EXPECT_GE(l.figures.phase_margin_deg, 33.6 - 0.05 - 1.6);
    EXPECT_GE(l.figures.peak_sensitivity_db, 6.3 - 0.05);
    EXPECT_LE(l.figures.peak_sensitivity_db, 6.3 + 0.5);
  }
}

TEST(LoopDesign, CoupledPlantIsRefused) {
  const sim::Scenario s =
      sim::load_scenario(ambd::test::repo_path("config/scenarios/model_c_pid_200hz.json"));
  EXPECT_THROW((void)analyze_loops(s, 0.0), config::ConfigError);
}

}  // namespace
}  // namespace ambd::daemon
