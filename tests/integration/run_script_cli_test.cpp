// The real-time daemon for a few seconds on the sim rig, driven as an operator would: `ambd run
// --script` levitates, calibrates the sensor runout at a slow roll, spins up and switches the
// compound controller's compensation on; SIGTERM lands it and the daemon exits 0. The event log
// shows every step; the runout table is stored per rotor and loaded at the next start. A bad
// script, or a corrupt stored table, stops the start.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {

namespace fs = std::filesystem;
using ambd::test::repo_path;
using ambd::test::run_ambd;

fs::path fresh_dir(const std::string& name) {
  return ambd::test::fresh_scratch_dir("ambd_run_script_cli", name);
}

std::vector<nlohmann::json> transitions(const fs::path& log) {
  std::ifstream in(log);
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(in, line);) {
    nlohmann::json j = nlohmann::json::parse(line);
    if (j["type"] == "transition") out.push_back(std::move(j));
  }
  return out;
}

TEST(RunScriptCli, LevitateSpinUpCompensateThenSigtermLands) {
  const fs::path dir = fresh_dir("run_in");
  // Runout calibrated at 1.0-4.0 s (2 Hz); compensation on at 7.1 s (60 Hz, inside the theta
  // schedule); SIGTERM at 8.5 s.
  const std::string cmd =
      std::string("sh -c '") + AMBD_BINARY + " run --config " +
      repo_path("config/ambd_compound.json") + " --script " +
      repo_path("config/scripts/compound_run_in.json") + " --duration-s 30 --state-dir " +
      (dir / "state").string() + " --log-dir " + (dir / "log").string() + " > " +
      (dir / "out.txt").string() + " 2>&1 & pid=$!; sleep 8.5; kill -TERM $pid; wait $pid'";
  const int status = std::system(cmd.c_str());
  std::ifstream out_file(dir / "out.txt");
  const std::string output((std::istreambuf_iterator<char>(out_file)),
                           std::istreambuf_iterator<char>());
  ASSERT_TRUE(WIFEXITED(status)) << output;
  EXPECT_EQ(WEXITSTATUS(status), 0) << output;
  EXPECT_NE(output.find("SIGTERM: landing"), std::string::npos) << output;

  std::vector<std::string> path;
  for (const auto& t : transitions(dir / "log" / "events.jsonl")) {
    path.push_back(t["from"].get<std::string>() + "->" + t["to"].get<std::string>());
  }
  const std::vector<std::string> expected = {"idle->levitating", "levitating->levitated",
                                             "levitated->compensating", "compensating->landing",
                                             "landing->idle"};
  EXPECT_EQ(path, expected) << output;

  // The slow roll's table, stored for this rotor (records.rotor of config/ambd_compound.json):
  // the plant's 0.20 um of 1x runout at 0 deg on x and -90 deg on y.
  const fs::path stored = dir / "state" / "runout-paper-a-sim.json";
  ASSERT_TRUE(fs::exists(stored)) << output;
  EXPECT_NE(output.find("runout: stored in"), std::string::npos) << output;
  const nlohmann::json table = ambd::test::read_json_file(stored);
  EXPECT_EQ(table["format"], "ambd-runout-1");
  EXPECT_EQ(table["rotor"], "paper-a-sim");
  EXPECT_NEAR(table["speed_hz"].get<double>(), 2.0, 0.01);
  ASSERT_EQ(table["per_axis"].size(), 2u);
  const nlohmann::json& x1 = table["per_axis"][0][0];
  const nlohmann::json& y1 = table["per_axis"][1][0];
  EXPECT_EQ(x1["order"], 1);
  EXPECT_NEAR(x1["amplitude_m"].get<double>(), 0.20e-6, 0.02e-6);
  EXPECT_NEAR(x1["phase_deg"].get<double>(), 0.0, 5.0);
  EXPECT_NEAR(y1["amplitude_m"].get<double>(), 0.20e-6, 0.02e-6);
  EXPECT_NEAR(y1["phase_deg"].get<double>(), -90.0, 5.0);
  // And logged, with the calibration's reply before it.
  std::ifstream log(dir / "log" / "events.jsonl");
  bool accepted = false, logged = false;
  for (std::string line; std::getline(log, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j["type"] == "command_reply" && j.value("command", "") == "calibrate_runout") {
      accepted = j.value("accepted", false);
    }
    if (j["type"] == "runout_calibrated") {
      logged = accepted && j["file"] == "runout-paper-a-sim.json" && j["table"] == table;
    }
  }
  EXPECT_TRUE(logged) << output;
}

// A stored table in the state directory, as a calibration writes it.
nlohmann::json stored_table(int order) {
  nlohmann::json axis =
      nlohmann::json::array({{{"order", order}, {"amplitude_m", 0.2e-6}, {"phase_deg", 0.0}}});
  return {{"format", "ambd-runout-1"},
          {"rotor", "paper-a-sim"},
          {"calibrated", "2026-12-20T10:00:00.000Z"},
          {"speed_hz", 2.0},
          {"axes", {"x", "y"}},
          {"per_axis", {axis, axis}}};
}

ambd::test::CliRun idle_run(const fs::path& dir) {
  return run_ambd("run --config " + repo_path("config/ambd_compound.json") +
                  " --duration-s 0.2 --state-dir " + (dir / "state").string() + " --log-dir " +
                  (dir / "log").string());
}

TEST(RunScriptCli, AStoredRunoutTableIsLoadedAtStart) {
  const fs::path dir = fresh_dir("stored_runout");
  fs::create_directories(dir / "state");
  ambd::test::write_json_file(dir / "state" / "runout-paper-a-sim.json", stored_table(1));
  const auto r = idle_run(dir);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("runout-paper-a-sim.json loaded"), std::string::npos) << r.output;
}

TEST(RunScriptCli, AStoredTableOfOtherOrdersOrAnotherRotorStopsTheStart) {
  const fs::path dir = fresh_dir("bad_runout");
  fs::create_directories(dir / "state");
  const fs::path file = dir / "state" / "runout-paper-a-sim.json";
  ambd::test::write_json_file(file, stored_table(3));  // the controller calibrates 1x only
  auto r = idle_run(dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("runout-paper-a-sim.json:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is not one of the configured runout orders"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("levitat"), std::string::npos) << r.output;

  nlohmann::json other = stored_table(1);
  other["rotor"] = "spare-rotor";
  ambd::test::write_json_file(file, other);
  r = idle_run(dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("a table of another rotor"), std::string::npos) << r.output;

  std::ofstream(file) << "{\"format\": \"ambd-runout-1\",\n";  // cut off mid-write
  r = idle_run(dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("runout-paper-a-sim.json"), std::string::npos) << r.output;
}

TEST(RunScriptCli, ANonOperatorCommandStopsTheStartWithTheLine) {
  const fs::path dir = fresh_dir("bad");
  const fs::path script = dir / "script.json";
  std::ofstream(script) << "{\n  \"commands\": [\n    {\"t_s\": 0, \"command\": \"levitate\"},\n"
                           "    {\"t_s\": 1, \"command\": \"set_notch_theta\", \"theta_deg\": 10}"
                           "\n  ]\n}\n";
  const auto r = run_ambd("run --config " + repo_path("config/ambd_compound.json") + " --script " +
                          script.string() + " --state-dir " + (dir / "state").string() +
                          " --log-dir " + (dir / "log").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("script.json:4:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is not available with a supervisor"), std::string::npos) << r.output;
  // Nothing was energised: the daemon stopped before its loop ran.
  EXPECT_EQ(r.output.find("levitating"), std::string::npos) << r.output;
}

TEST(RunScriptCli, AnUnknownCommandKeyIsAnError) {
  const fs::path dir = fresh_dir("unknown_key");
  const fs::path script = dir / "script.json";
  std::ofstream(script) << "{\"commands\": [{\"t_s\": 0, \"command\": \"levitate\", "
                           "\"ramp\": 1}]}\n";
  const auto r = run_ambd("run --config " + ambd::test::repo_path("config/ambd.json") +
                          " --script " + script.string() + " --state-dir " +
                          (dir / "state").string() + " --log-dir " + (dir / "log").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("ramp"), std::string::npos) << r.output;
}

TEST(RunScriptCli, ARotorNameThatIsNoFileNameIsAConfigError) {
  const fs::path dir = fresh_dir("bad_rotor");
  nlohmann::json cfg = ambd::test::read_shipped_json("config/ambd_compound.json");
  cfg["records"]["rotor"] = "../counters";
  ambd::test::write_json_file(dir / "bad.json", cfg);
  const auto r = run_ambd("check-config " + (dir / "bad.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/records/rotor: must be 1 to 64 letters"), std::string::npos)
      << r.output;
}

}  // namespace
