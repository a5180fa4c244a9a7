// The "compound" controller kind: the shipped files build the controller they describe, the
// config is read strictly, a stored runout table loads, and the scenario side (compensation
// commands, window series) is checked.
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "control/controllers/compound_controller.hpp"
#include "daemon/config/controller_factory.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/sim/scenario.hpp"
#include "tests/repo_path.hpp"

namespace ambd::config {
namespace {

constexpr double kTs = 1e-4;

std::unique_ptr<control::Controller> build(const std::string& text, std::size_t axes = 2) {
  const JsonSource src = parse_json(text, "c.json");
  ObjectReader r(src, src.root, "");
  auto c = make_controller(r, axes, kTs);
  r.finish();
  return c;
}

std::string error_of(const std::string& text, std::size_t axes = 2) {
  try {
    (void)build(text, axes);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const std::string kPid =
    R"("pid": {"kp_A_per_m": 30000, "ti_s": 0.15, "td_s": 0.0023333, "tf_s": 5e-7,
              "output_limit_A": 4})";

std::string compound(const std::string& extra) {
  return R"({"kind": "compound", )" + kPid +
         R"(, "design_plant": {"k_x_N_m": 2.8e6, "k_i_N_A": 416}, "notch": {"theta_deg": -55})" +
         extra + "}";
}

TEST(CompoundFactory, ShippedFileBuildsWhatItDescribes) {
  const JsonSource src =
      load_json_file(ambd::test::repo_path("config/controllers/compound_paper_a.json"));
  ObjectReader r(src, src.root, "");
  auto c = make_controller(r, 2, kTs);
  r.finish();
  const auto* cc = dynamic_cast<const control::CompoundController*>(c.get());
  ASSERT_NE(cc, nullptr);
  const control::CompoundControllerParams& p = cc->params();
  EXPECT_TRUE(p.parts.rc && p.parts.anf && p.parts.gcm && p.parts.runout);
  EXPECT_DOUBLE_EQ(p.rc.gain_A_per_A, 0.0101);
  EXPECT_DOUBLE_EQ(p.rc.lead_samples, 4.5);
  EXPECT_DOUBLE_EQ(p.notch.eps_rad_s, 100.0);
  EXPECT_NEAR(p.notch.theta_rad, -55.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.gcm.k_x_N_m, 2.8e6);
  EXPECT_TRUE(p.gcm_feedforward);
  EXPECT_NEAR(p.current_loop_delay_s, 1.5e-4, 1e-12);
  EXPECT_EQ(p.runout_orders, std::vector<int>{1});
  EXPECT_DOUBLE_EQ(p.rc_forgetting_1x, 0.99);
  EXPECT_FALSE(cc->compensating());  // switched on by a command, from the PID steady state
}

TEST(CompoundFactory, ModelCFileMovesTheEstimateToTheBearingPlanes) {
  const JsonSource src =
      load_json_file(ambd::test::repo_path("config/controllers/compound_paper_a_rotor.json"));
  ObjectReader r(src, src.root, "");
  auto c = make_controller(r, 4, kTs);
  r.finish();
  const auto* cc = dynamic_cast<const control::CompoundController*>(c.get());
  ASSERT_NE(cc, nullptr);
  // x_bearing = (1 + l_m/l_s)/2 x_own + (1 - l_m/l_s)/2 x_other, l_m 0.123, l_s 0.168.
  EXPECT_NEAR(cc->params().bearing_mix_own, 0.5 * (1.0 + 0.123 / 0.168), 1e-12);
  EXPECT_NEAR(cc->params().bearing_mix_other, 0.5 * (1.0 - 0.123 / 0.168), 1e-12);
  EXPECT_TRUE(cc->params().modal_notch);
  EXPECT_NEAR(cc->params().notch.theta_rad, -100.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(cc->params().conical_theta_rad, 30.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NE(error_of(compound(R"(, "design_plant": {"k_x_N_m": 1, "k_i_N_A": 1, "l_m_m": 0.1,
                                "l_s_m": 0.2})")),
            "");
}

TEST(CompoundFactory, RejectsInconsistentOrUnknownSettings) {
  EXPECT_NE(error_of(compound(R"(, "parts": {"anf": false})"))
                .find("needs \"anf\" (its estimate) and \"rc\""),
            std::string::npos);
  EXPECT_NE(error_of(compound(R"(, "repetitive": {"forgetting": 1.0})")).find("forgetting"),
            std::string::npos);
  EXPECT_NE(error_of(compound(R"(, "repetitive": {"gain": 0.01})")).find("unknown key"),
            std::string::npos);
  // The notch phase has no safe default: it must be given when the notch is used.
  const std::string no_notch = R"({"kind": "compound", )" + kPid +
                               R"(, "design_plant": {"k_x_N_m": 2.8e6, "k_i_N_A": 416}})";
  EXPECT_NE(error_of(no_notch).find("/notch"), std::string::npos);
  EXPECT_NE(error_of(compound(""), 3).find("2 or 4 axes"), std::string::npos);
  const std::string modal = R"({"kind": "compound", )" + kPid +
                            R"(, "design_plant": {"k_x_N_m": 2.8e6, "k_i_N_A": 416},
      "notch": {"theta_deg": -55, "coordinates": "modal", "conical_theta_deg": 30}})";
  EXPECT_NE(error_of(modal).find("modal needs 4 axes"), std::string::npos);
  EXPECT_EQ(error_of(modal, 4), "");
}

TEST(CompoundFactory, LoadsAStoredRunoutTable) {
  auto c = build(compound(R"(, "runout": {"orders": [1, 3], "table": {"rotor": "r1", "per_axis": [
      [{"order": 1, "amplitude_m": 2e-7, "phase_deg": 0}, {"order": 3, "amplitude_m": 1.5e-7, "phase_deg": 30}],
      [{"order": 3, "amplitude_m": 1.5e-7, "phase_deg": -60}, {"order": 1, "amplitude_m": 2e-7, "phase_deg": -90}]]}})"));
  const auto* cc = dynamic_cast<const control::CompoundController*>(c.get());
  ASSERT_NE(cc, nullptr);
  const control::RunoutTable& t = cc->runout_table();
  ASSERT_TRUE(t.valid());
  EXPECT_NEAR(t.amplitude_m(1, t.index_of(1)), 2e-7, 1e-15);
  EXPECT_NEAR(t.sine_phase_rad(1, t.index_of(1)), -std::numbers::pi / 2.0, 1e-12);
  EXPECT_NEAR(t.sine_phase_rad(0, t.index_of(3)), std::numbers::pi / 6.0, 1e-12);
  // Every configured order once per axis.
  EXPECT_NE(error_of(compound(R"(, "runout": {"orders": [1, 3], "table": {"per_axis": [
      [{"order": 1, "amplitude_m": 2e-7, "phase_deg": 0}],
      [{"order": 1, "amplitude_m": 2e-7, "phase_deg": 0}]]}})"))
                .find("each configured runout order once"),
            std::string::npos);
}

TEST(CompoundScenario, WindowSeriesExpandsIntoBackToBackWindows) {
  const sim::Scenario s =
      sim::load_scenario(ambd::test::repo_path("config/scenarios/paper_a_compound_200hz.json"));
  int series = 0;
  double last_to = -1.0;
  for (const auto& w : s.windows) {
    if (w.name.rfind("conv_", 0) != 0) continue;
    if (series == 0) {
      EXPECT_EQ(w.name, "conv_000");
      EXPECT_DOUBLE_EQ(w.from_s, 6.0);
    } else {
      EXPECT_NEAR(w.from_s, last_to, 1e-9);
    }
    EXPECT_NEAR(w.to_s - w.from_s, 0.05, 1e-9);
    last_to = w.to_s;
    ++series;
  }
  EXPECT_EQ(series, 40);
  EXPECT_NEAR(last_to, 8.0, 1e-9);
  bool calibrate = false;
  for (const auto& c : s.commands) {
    if (c.kind == config::CommandKind::kCalibrateRunout) {
      calibrate = true;
      EXPECT_DOUBLE_EQ(c.duration_s, 3.0);
    }
  }
  EXPECT_TRUE(calibrate);
}

}  // namespace
}  // namespace ambd::config
