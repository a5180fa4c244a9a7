// Fault injection at run time: `ambd run` with "fault_injection" enabled in its config
// injects the faults into the sim rig on the rig's clock, and the supervisor reacts as in
// the simulator (here: a displacement sensor reading NaN trips to faulted).
#include <string>

#include <gtest/gtest.h>

#include "cli_run.hpp"

namespace ambd::test {
namespace {

TEST(RunFaultsCli, EnabledFaultInjectionTripsTheDaemon) {
  nlohmann::json config = read_shipped_json("config/ambd.json");
  config["fault_injection"] = {
      {"enabled", true},
      {"faults",
       {{{"t_s", 1.0}, {"component", "displacement_sensor"}, {"axis", "x"}, {"kind", "garbage"}}}}};
  const auto path = scratch_path("ambd_run_faults", "ambd_faults.json");
  write_json_file(path, config);
  const CliRun r = run_ambd("run --config " + path.string() + " --levitate --duration-s 2");
  EXPECT_NE(r.output.find("fault injection enabled: 1 fault(s)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("state levitated"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sensor_fault"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stopped in faulted"), std::string::npos) << r.output;
}

TEST(RunFaultsCli, DisabledFaultInjectionInjectsNothing) {
  nlohmann::json config = read_shipped_json("config/ambd.json");
  config["fault_injection"]["enabled"] = false;
  config["fault_injection"]["faults"] = {
      {{"t_s", 0.5}, {"component", "displacement_sensor"}, {"axis", "x"}, {"kind", "garbage"}}};
  const auto path = scratch_path("ambd_run_faults", "ambd_no_faults.json");
  write_json_file(path, config);
  const CliRun r = run_ambd("run --config " + path.string() + " --levitate --duration-s 1.5");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("fault injection enabled"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("sensor_fault"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stopped: state idle"), std::string::npos) << r.output;
}

TEST(RunFaultsCli, CheckConfigRejectsAFaultThatDoesNotApply) {
  nlohmann::json config = read_shipped_json("config/ambd.json");
  config["fault_injection"]["faults"] = {
      {{"t_s", 0.5}, {"component", "amplifier"}, {"axis", "x"}, {"kind", "stuck"}}};
  const auto path = scratch_path("ambd_run_faults", "ambd_bad_fault.json");
  write_json_file(path, config);
  const CliRun r = run_ambd("check-config " + path.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("does not apply"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace ambd::test
