// The pieces the supervised simulator adds: the compound controller's fade of its harmonic
// output after compensation ends, the sim rig's motor and computation delay, and the
// scenario loader's rules for supervised runs and faults.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "control/controllers/compound_controller.hpp"
#include "control/plant/point_mass_plant.hpp"
#include "daemon/config/controller_factory.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/plant_params.hpp"
#include "daemon/rig/sim_rig.hpp"
#include "daemon/sim/scenario.hpp"
#include "tests/repo_path.hpp"

namespace ambd {
namespace {

constexpr double kTs = 1e-4;

std::unique_ptr<control::Controller> compound() {
  const config::JsonSource src =
      config::load_json_file(ambd::test::repo_path("config/controllers/compound_paper_a.json"));
  config::ObjectReader r(src, src.root, "");
  return config::make_controller(r, 2, kTs);
}

// A synthetic 200 Hz orbit and the currents the controller commanded a period earlier.
control::Measurement sample_at(long k, const control::AxisArray& last_A) {
  const double t = static_cast<double>(k) * kTs;
  const double w = 2.0 * std::numbers::pi * 200.0;
  control::Measurement m;
  m.displacement_m = {2e-6 * std::cos(w * t), 2e-6 * std::sin(w * t), 0.0, 0.0};
  m.current_A = last_A;
  m.speed_hz = 200.0;
  m.angle_rad = std::fmod(w * t, 2.0 * std::numbers::pi);
  return m;
}

TEST(CompensationFade, HeldHarmonicOutputScalesWithTheWeight) {
  // Two identical controllers on identical inputs; after the hand-over, A is faded with
  // weights 1, 0.5, 0 and B never (the plain hand-over: its PID keeps the whole command).
  // The PID is linear, so u_A - u_B = (w - 1) h with h the held harmonic output.
  auto a_ptr = compound();
  auto b_ptr = compound();
  auto& a = dynamic_cast<control::CompoundController&>(*a_ptr);
  auto& b = dynamic_cast<control::CompoundController&>(*b_ptr);
  control::AxisArray ua{}, ub{};
  const control::AxisArray ref{};
  long k = 0;
  ASSERT_TRUE(a.enable_compensation());
  ASSERT_TRUE(b.enable_compensation());
  for (; k < 3000; ++k) {  // 0.3 s: the RC (after rc_delay_s) and the feed-forward are on
    const control::AxisArray last = ua;
    a.step(sample_at(k, last), ref, ua);
    b.step(sample_at(k, last), ref, ub);
  }
  ASSERT_EQ(ua, ub);
  const control::AxisArray handed = ua;
  a.disable_compensation();
  b.disable_compensation();
  const double weights[] = {1.0, 0.5, 0.0};
  control::AxisArray diff[3];
  for (int i = 0; i < 3; ++i, ++k) {
    a.fade_compensation(weights[i]);
    const control::AxisArray last = ub;
    a.step(sample_at(k, last), ref, ua);
    b.step(sample_at(k, last), ref, ub);
    for (std::size_t ax = 0; ax < 2; ++ax) diff[i][ax] = ua[ax] - ub[ax];
  }
  for (std::size_t ax = 0; ax < 2; ++ax) {
    EXPECT_NEAR(diff[0][ax], 0.0, 1e-12);  // weight 1: the same as the plain hand-over
    const double h = -diff[2][ax];
    EXPECT_GT(std::abs(h), 1e-3) << "no harmonic output to fade on axis " << ax;
    EXPECT_NEAR(diff[1][ax], -0.5 * h, 1e-9);
    EXPECT_LT(std::abs(handed[ax]), 4.0);
  }
  // Weight 0 ends the fade: further calls change nothing.
  a.fade_compensation(0.7);
  const control::AxisArray last = ub;
  a.step(sample_at(k, last), ref, ua);
  b.step(sample_at(k, last), ref, ub);
  for (std::size_t ax = 0; ax < 2; ++ax) EXPECT_NEAR(ua[ax] - ub[ax], diff[2][ax], 1e-9);
}

plant::PointMassParams quiet() {
  plant::PointMassParams p;
  p.noise = {0.0, 0.0};
  return p;
}

TEST(SimRigMotor, FollowsTheSetpointWithItsAccelerationLimit) {
  daemon::SimRigConfig c;
  c.motor_accel_hz_per_s = 20.0;
  daemon::SimRig rig(std::make_unique<plant::PointMassPlant>(quiet(), 1), kTs, c);
  daemon::RigCommand cmd;
  cmd.speed_setpoint_hz = 50.0;
  daemon::RigSample s;
  for (int k = 0; k < 10000; ++k) (void)rig.write(cmd);  // 1 s
  EXPECT_NEAR(rig.motor_speed_hz(), 20.0, 1e-9);
  (void)rig.read(s);
  EXPECT_NEAR(s.measurement.speed_hz, 20.0, 1e-9);
  for (int k = 0; k < 20000; ++k) (void)rig.write(cmd);
  EXPECT_DOUBLE_EQ(rig.motor_speed_hz(), 50.0);
  rig.impose_speed_hz(7.0);
  (void)rig.write(cmd);
  EXPECT_DOUBLE_EQ(rig.motor_speed_hz(), 7.0);
}

TEST(SimRigDelay, TheCommandActsDelaySamplesLater) {
  daemon::SimRigConfig c;
  c.delay_samples = 2;
  daemon::SimRig rig(std::make_unique<plant::PointMassPlant>(quiet(), 1), kTs, c);
  daemon::RigCommand cmd;
  cmd.coils_on = true;
  cmd.current_ref_A = {1.0, 2.0, 0.0, 0.0};
  (void)rig.write(cmd);
  EXPECT_EQ(rig.applied_A()[0], 0.0);
  cmd.current_ref_A = {3.0, 4.0, 0.0, 0.0};
  (void)rig.write(cmd);
  EXPECT_EQ(rig.applied_A()[0], 0.0);
  (void)rig.write(cmd);
  EXPECT_EQ(rig.applied_A()[0], 1.0);
  EXPECT_EQ(rig.applied_A()[1], 2.0);
  cmd.coils_on = false;  // disabling the amplifiers is not delayed
  (void)rig.write(cmd);
  EXPECT_EQ(rig.applied_A()[0], 0.0);
}

std::string write_scenario(const std::string& name, const std::string& extra) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("ambd_supervised_sim_" + std::to_string(getpid()) + "_" + name + ".json");
  // In a scratch folder: the files it names are absolute.
  std::ofstream(p) << "{\"name\": \"t\", \"duration_s\": 1, \"seed\": 1,\n"
                      "\"plant\": {\"model\": \"A\", \"params\": \""
                   << ambd::test::repo_path("config/plants/paper_a.json")
                   << "\", \"initial\": {\"on_touchdown\": true}},\n"
                      "\"controller\": \""
                   << ambd::test::repo_path("config/controllers/pid_paper_a.json")
                   << "\",\n"
                      "\"windows\": []"
                   << extra << "}\n";
  return p.string();
}

std::string load_error(const std::string& path) {
  try {
    (void)sim::load_scenario(path);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SupervisedScenario, FaultsAndOperatorCommandsNeedASupervisor) {
  const std::string fault =
      ",\n\"fault_injection\": {\"enabled\": true, \"faults\": [{\"t_s\": 0.5, \"component\": "
      "\"speed_signal\", \"kind\": \"off\"}]}";
  EXPECT_NE(load_error(write_scenario("f", fault)).find("need \"supervisor\""), std::string::npos);
  const std::string set_speed =
      ",\n\"commands\": [{\"t_s\": 0.5, \"command\": \"set_speed\", \"speed_hz\": 10}]";
  EXPECT_NE(load_error(write_scenario("s", set_speed)).find("operator command"), std::string::npos);
  const std::string sup =
      ",\n\"supervisor\": \"" + ambd::test::repo_path("config/supervisor/supervisor.json") + "\"";
  EXPECT_EQ(load_error(write_scenario("ok", sup + fault + set_speed.substr(0, 0))), "");
  const sim::Scenario s = sim::load_scenario(write_scenario("ok2", sup + fault));
  ASSERT_TRUE(s.supervised.has_value());
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_EQ(s.faults[0].component, daemon::FaultComponent::kSpeedSignal);
  EXPECT_DOUBLE_EQ(s.supervised->loop.limiter.current_limit_A, 4.0);  // paper_a.json
}

// A file of the older schema fails naming the key that replaced its own (docs/config.md).
TEST(SupervisedScenario, OldKeysAreRefusedNamingTheNewOnes) {
  const std::string sup =
      ",\n\"supervisor\": \"" + ambd::test::repo_path("config/supervisor/supervisor.json") + "\"";
  EXPECT_NE(load_error(write_scenario("old_loop", sup + ",\n\"loop\": {\"stuck_samples\": 0}"))
                .find("/loop/stuck_samples: `loop.stuck_samples` is now `sanity.stuck_samples`"),
            std::string::npos);
  EXPECT_NE(load_error(write_scenario("old_limit", sup + ",\n\"loop\": {\"current_limit_A\": 3}"))
                .find("`loop.current_limit_A` is now `limiter.current_limit_A`"),
            std::string::npos);
  EXPECT_NE(load_error(write_scenario("old_faults", sup + ",\n\"faults\": []"))
                .find("`faults` is now `fault_injection.faults`"),
            std::string::npos);
  // The daemon config's old rate key, and a plant parameter by its old, unitless name.
  const std::string paper_a = ambd::test::repo_path("config/plants/paper_a.json");
  auto daemon_error = [](const std::string& name, const std::string& extra) {
    const auto p = std::filesystem::temp_directory_path() /
                   ("ambd_supervised_sim_" + std::to_string(getpid()) + "_" + name + ".json");
    std::ofstream(p) << "{\"controller\": \""
                     << ambd::test::repo_path("config/controllers/pid_paper_a.json") << "\", "
                     << extra << "}\n";
    try {
      (void)daemon::load_daemon_config(p.string());
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(daemon_error("old_rate", "\"plant\": {\"model\": \"A\", \"params\": \"" + paper_a +
                                         "\"}, \"rt\": {\"rate_hz\": 5000}")
                .find("`rt.rate_hz` is now `control_rate_hz`"),
            std::string::npos);
  EXPECT_NE(daemon_error("old_param", "\"plant\": {\"model\": \"A\", \"params\": \"" + paper_a +
                                          "\", \"overrides\": {\"eccentricity\": 1e-6}}")
                .find("`plant.overrides.eccentricity` is now `eccentricity_m`"),
            std::string::npos);
  EXPECT_EQ(daemon_error("new_names", "\"plant\": {\"model\": \"A\", \"params\": \"" + paper_a +
                                          "\", \"overrides\": "
                                          "{\"eccentricity_m\": 1e-6}}, \"control_rate_hz\": 5000"),
            "");
  // The new names load, and say what they set.
  const sim::Scenario s = sim::load_scenario(write_scenario(
      "new", sup + ",\n\"limiter\": {\"current_limit_A\": 3}, \"sanity\": {\"stuck_samples\": 0},"
                   " \"sim_rig\": {\"motor_accel_hz_per_s\": 7}"));
  ASSERT_TRUE(s.supervised.has_value());
  EXPECT_DOUBLE_EQ(s.supervised->loop.limiter.current_limit_A, 3.0);
  EXPECT_EQ(s.supervised->loop.sanity.stuck_samples, 0u);
  EXPECT_DOUBLE_EQ(s.supervised->motor_accel_hz_per_s, 7.0);
  // Without a supervisor the loop's sections have nothing to set.
  EXPECT_NE(load_error(write_scenario("unsupervised", ",\n\"sanity\": {\"stuck_samples\": 0}"))
                .find("only with \"supervisor\""),
            std::string::npos);
}

TEST(SupervisedScenario, StrictFaultParsing) {
  const std::string sup =
      ",\n\"supervisor\": \"" + ambd::test::repo_path("config/supervisor/supervisor.json") + "\"";
  const std::string no_axis =
      ",\n\"fault_injection\": {\"enabled\": true, \"faults\": [{\"t_s\": 0.5, \"component\": "
      "\"displacement_sensor\", \"kind\": \"off\"}]}";
  EXPECT_NE(load_error(write_scenario("a", sup + no_axis)).find("axis"), std::string::npos);
  const std::string unknown =
      ",\n\"fault_injection\": {\"enabled\": true, \"faults\": [{\"t_s\": 0.5, \"component\": "
      "\"speed_signal\", \"kind\": \"off\", \"sigma\": 1}]}";
  EXPECT_NE(load_error(write_scenario("u", sup + unknown)).find("sigma"), std::string::npos);
  const std::string reference =
      ",\n\"commands\": [{\"t_s\": 0.5, \"command\": \"reference\", \"axis\": \"x\", "
      "\"value_m\": 1e-6}]";
  EXPECT_NE(load_error(write_scenario("r", sup + reference))
                .find("not available with a "
                      "supervisor"),
            std::string::npos);
}

}  // namespace
}  // namespace ambd
