// A modal notch's conical phase is scheduled by the supervisor like its translational one
// (docs/supervisor.md): `ambd simulate` refuses, before anything runs, a modal controller with a
// schedule that has no conical phases, and a schedule with conical phases for a controller that
// has no modal notch.
#include <string>

#include <gtest/gtest.h>

#include "cli_run.hpp"

namespace ambd::test {
namespace {

using nlohmann::json;

std::filesystem::path scratch(const std::string& name) {
  return scratch_path("ambd_modal_schedule_cli_test", name);
}

/// The supervised ramp's supervisor file with its schedule replaced.
std::string supervisor_with(const json& schedule, const std::string& tag) {
  json sup = read_shipped_json("config/supervisor/supervisor_paper_a_compound_ramp.json");
  sup["supervisor"]["compensation"]["theta_schedule"] = schedule;
  const auto path = scratch(tag + "_supervisor.json");
  write_json_file(path, sup);
  return path.string();
}

/// The supervised model A ramp with its paths absolute, on the given plant (model A or C), with
/// the given controller and supervisor.
CliRun simulate(const std::string& model, const std::string& controller,
                const std::string& supervisor, const std::string& tag) {
  json s = read_shipped_json("config/scenarios/paper_a_compound_ramp_scheduled.json");
  s["plant"]["model"] = model;
  s["plant"]["params"] =
      repo_path(model == "C" ? "config/plants/paper_a_rotor.json" : "config/plants/paper_a.json");
  s["controller"] = repo_path(controller);
  s["supervisor"] = supervisor;
  const auto path = scratch(tag + "_scenario.json");
  write_json_file(path, s);
  return run_ambd("simulate " + path.string() + " --quiet --out " +
                  scratch(tag + "_report.json").string());
}

void expect_refused(const CliRun& run, const std::string& reason) {
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find(reason), std::string::npos) << run.output;
}

TEST(ModalScheduleCli, ConicalPhasesAndAModalNotchComeTogether) {
  const json plain = json::array(
      {{{"speed_hz", 10}, {"theta_deg", -100}}, {{"speed_hz", 300}, {"theta_deg", -100}}});
  const json conical =
      json::array({{{"speed_hz", 10}, {"theta_deg", -100}, {"conical_theta_deg", 30}},
                   {{"speed_hz", 300}, {"theta_deg", -100}, {"conical_theta_deg", 30}}});
  // Model A's one-plane controller (no modal notch) with conical phases.
  const CliRun a = simulate("A", "config/controllers/compound_paper_a.json",
                            supervisor_with(conical, "a_conical"), "a_conical");
  expect_refused(a, "conical phases but the controller has no modal notch");
  // Model C's modal controller with a schedule of translational phases only.
  const CliRun c = simulate("C", "config/controllers/compound_paper_a_rotor.json",
                            supervisor_with(plain, "c_plain"), "c_plain");
  expect_refused(c, "modal notch needs a theta schedule with conical phases");
}

}  // namespace
}  // namespace ambd::test
