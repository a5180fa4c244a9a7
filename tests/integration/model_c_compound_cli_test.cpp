// Model C (4-DOF rigid rotor) under the compound controller through the real `ambd simulate`:
// the 200 Hz scenario must stay compensating with either plant integration, and with a couple
// unbalance that excites the conical mode on purpose.
//
// Why both: config/plants/paper_a_rotor.json is mirror-symmetric (equal bearings, static
// unbalance only, the same runout on both planes), so the conical (antiphase) 1x loop is
// excited only by rounding. RK4 keeps the tilt exactly zero; the exact plant step's matrix
// exponential does not, and a controller whose conical loop is unstable (theta -90 deg and
// K_rc 0.0101 A/A grew it at about 40 1/s) diverged with one and converged with the other.
// The couple unbalance makes the result independent of rounding.
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "harmonic_report.hpp"

namespace {

namespace fs = std::filesystem;

using ambd::test::level;

fs::path temp_path(const std::string& name) {
  return ambd::test::scratch_path("ambd_model_c_compound_cli_test", name);
}

/// The shipped scenario with its paths made absolute, the plant integration set and, when
/// couple_eccentricity_m > 0, the plant parameters with that couple unbalance.
nlohmann::json scenario(const std::string& integration, double couple_eccentricity_m,
                        const std::string& tag) {
  nlohmann::json s = ambd::test::read_shipped_json("config/scenarios/model_c_compound_200hz.json");
  s["name"] = tag;
  std::string params = s.at("plant").at("params").get<std::string>();
  if (couple_eccentricity_m > 0.0) {
    nlohmann::json p = ambd::test::read_json_file(params);
    p["params"]["couple_eccentricity"]["value"] = couple_eccentricity_m;
    p["params"]["couple_phase"]["value"] = 40.0;
    const fs::path pp = temp_path(tag + "_plant.json");
    ambd::test::write_json_file(pp, p);
    params = pp.string();
  }
  s["plant"]["params"] = params;
  s["plant"]["integration"] = integration;
  return s;
}

nlohmann::json simulate(const nlohmann::json& s) {
  const std::string tag = s.at("name").get<std::string>();
  const fs::path sp = temp_path(tag + "_scenario.json");
  const fs::path out = temp_path(tag + "_report.json");
  ambd::test::write_json_file(sp, s);
  const ambd::test::CliRun r =
      ambd::test::run_ambd("simulate " + sp.string() + " --quiet --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return ambd::test::read_json_file(out);
}

/// Compensating to the end: no fallback, and every bearing axis's force harmonics far below
/// the PID's (1x by one_x_db: the PID's 32 dB re 1 N to about -50 dB; 3x and 5x by 40 dB).
void expect_converged(const nlohmann::json& rep, double one_x_db = 60.0) {
  ASSERT_TRUE(rep.at("ok").get<bool>());
  EXPECT_EQ(rep.at("touchdowns").get<int>(), 0);
  for (const auto& e : rep.at("events")) {
    EXPECT_NE(e.at("type").get<std::string>(), "fallback_to_pid") << e.dump();
  }
  for (const char* axis : {"f_xA", "f_yA", "f_xB", "f_yB"}) {
    SCOPED_TRACE(axis);
    EXPECT_LT(level(rep, "final", axis, "1"), level(rep, "pid", axis, "1") - one_x_db);
    EXPECT_LT(level(rep, "final", axis, "3"), level(rep, "pid", axis, "3") - 40.0);
    EXPECT_LT(level(rep, "final", axis, "5"), level(rep, "pid", axis, "5") - 40.0);
    // Still converged in the last 50 ms (a slowly growing mode shows here first).
    EXPECT_LT(level(rep, "conv_039", axis, "1"), level(rep, "pid", axis, "1") - one_x_db);
  }
}

TEST(ModelCCompoundCli, ExactAndRk4PlantsBothStayCompensatingAndAgree) {
  const nlohmann::json exact = simulate(scenario("exact", 0.0, "mc_exact"));
  const nlohmann::json rk4 = simulate(scenario("rk4", 0.0, "mc_rk4"));
  {
    SCOPED_TRACE("exact");
    expect_converged(exact);
  }
  {
    SCOPED_TRACE("rk4");
    expect_converged(rk4);
  }
  // The two integrations of the same linear plant off the rings: the same closed loop.
  for (const auto& [name, w] : exact.at("windows").items()) {
    for (const char* o : ambd::test::kForceOrders) {
      EXPECT_NEAR(level(exact, name, "f_xA", o), level(rk4, name, "f_xA", o), 0.5)
          << name << " " << o << "x";
    }
  }
}

TEST(ModelCCompoundCli, ConicalModeExcitedByACoupleUnbalanceConverges) {
  // 0.1 um of couple unbalance (a tenth of the static one) at 40 deg: the conical 1x loop
  // carries a real disturbance instead of rounding.
  const nlohmann::json rep = simulate(scenario("exact", 1e-7, "mc_couple"));
  expect_converged(rep);
  // It did tilt the rotor: planes A and B differ under PID.
  EXPECT_GT(std::abs(level(rep, "pid", "f_xA", "1") - level(rep, "pid", "f_xB", "1")), 0.1);
}

/// The scenario with the controller's notch settings replaced.
nlohmann::json with_notch(nlohmann::json s, const nlohmann::json& notch, const std::string& tag) {
  nlohmann::json c = ambd::test::read_json_file(s.at("controller").get<std::string>());
  c["notch"] = notch;
  const fs::path cp = temp_path(tag + "_controller.json");
  ambd::test::write_json_file(cp, c);
  s["controller"] = cp.string();
  s["name"] = tag;
  return s;
}

// The modal notch (compound_controller.hpp): with the conical mode excited, each mode's phase
// has room on its own, 60 deg either side of the shipped -100 / 30 deg with the other at its
// centre, while one phase for both planes at the translational centre lets the conical 1x loop
// diverge and the controller fall back to PID.
TEST(ModelCCompoundCli, ModalNotchGivesEachModeItsOwnPhaseRoom) {
  const nlohmann::json base = scenario("exact", 1e-7, "mc_modal");
  for (const auto& [theta, conical] :
       {std::pair{-160, 30}, std::pair{-40, 30}, std::pair{-100, -30}, std::pair{-100, 90}}) {
    const std::string tag =
        "mc_modal_" + std::to_string(-theta) + "_" + std::to_string(conical + 100);
    SCOPED_TRACE(tag);
    expect_converged(simulate(with_notch(base,
                                         {{"eps_rad_s", 200},
                                          {"coordinates", "modal"},
                                          {"theta_deg", theta},
                                          {"conical_theta_deg", conical}},
                                         tag)));
  }
  const nlohmann::json planes =
      simulate(with_notch(base, {{"eps_rad_s", 200}, {"theta_deg", -100}}, "mc_planes_minus100"));
  bool fell_back = false;
  for (const auto& e : planes.at("events")) {
    fell_back = fell_back || e.at("type").get<std::string>() == "fallback_to_pid";
  }
  EXPECT_TRUE(fell_back);
}

// A real rig is not mirror-symmetric: the modes couple. With the bearings 11 % apart in k_x (and
// the controller's G_cm designed for neither) the modal notch still converges without a
// fallback; 1x ends 42 dB below PID only (ambd simulate), limited by G_cm's k_x error.
TEST(ModelCCompoundCli, ModalNotchConvergesOnAsymmetricBearings) {
  nlohmann::json s = scenario("exact", 1e-7, "mc_asymmetric");
  s["plant"]["overrides"] = {{"k_x_A", 2.5e6}, {"k_x_B", 3.1e6}};
  expect_converged(simulate(s), 35.0);
}

// The scenario command set_notch_theta moves the conical phase of a modal notch on its own:
// set outside the conical mode's stable interval at 200 Hz ([-47.7, 95.1] deg, docs/stability.md)
// the conical loop diverges and the controller falls back to PID; on a one-plane controller the
// key is refused at load with the reason.
TEST(ModelCCompoundCli, SetNotchThetaMovesTheConicalPhase) {
  nlohmann::json s = scenario("exact", 1e-7, "mc_set_conical");
  s["commands"].push_back(
      {{"t_s", 7.0}, {"command", "set_notch_theta"}, {"conical_theta_deg", 160}});
  const nlohmann::json rep = simulate(s);
  bool fell_back = false;
  bool accepted = false;
  for (const auto& e : rep.at("events")) {
    const std::string type = e.at("type").get<std::string>();
    fell_back = fell_back || (type == "fallback_to_pid" && e.at("t_s").get<double>() > 7.0);
    if (e.value("command", "") == "set_notch_theta") {
      accepted = e.at("accepted").get<bool>();
      EXPECT_DOUBLE_EQ(e.at("conical_theta_deg").get<double>(), 160.0);
      EXPECT_FALSE(e.contains("theta_deg"));
    }
  }
  EXPECT_TRUE(accepted);
  EXPECT_TRUE(fell_back);

  nlohmann::json one_plane =
      ambd::test::read_shipped_json("config/scenarios/paper_a_compound_250hz.json");
  one_plane["name"] = "a_conical";
  for (auto& c : one_plane["commands"]) {
    if (c.at("command") == "set_notch_theta") c["conical_theta_deg"] = 30;
  }
  const fs::path sp = temp_path("a_conical_scenario.json");
  ambd::test::write_json_file(sp, one_plane);
  const ambd::test::CliRun r = ambd::test::run_ambd("simulate " + sp.string() + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("needs a controller with a modal notch"), std::string::npos) << r.output;
}

}  // namespace
