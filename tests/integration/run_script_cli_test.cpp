// The real-time daemon for a few seconds on the sim rig, driven as an operator would: `ambd run
// --script` levitates, spins up and switches the compound controller's compensation on; SIGTERM
// lands it and the daemon exits 0. The event log shows every step. A bad script stops the start.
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
  // Compensation goes on at 3.8 s (60 Hz, inside the theta schedule); SIGTERM at 5.5 s.
  const std::string cmd =
      std::string("sh -c '") + AMBD_BINARY + " run --config " +
      repo_path("config/ambd_compound.json") + " --script " +
      repo_path("config/scripts/compound_run_in.json") + " --duration-s 30 --state-dir " +
      (dir / "state").string() + " --log-dir " + (dir / "log").string() + " > " +
      (dir / "out.txt").string() + " 2>&1 & pid=$!; sleep 5.5; kill -TERM $pid; wait $pid'";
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
}

TEST(RunScriptCli, ANonOperatorCommandStopsTheStartWithTheLine) {
  const fs::path dir = fresh_dir("bad");
  const fs::path script = dir / "script.json";
  std::ofstream(script) << "{\n  \"commands\": [\n    {\"t_s\": 0, \"command\": \"levitate\"},\n"
                           "    {\"t_s\": 1, \"command\": \"calibrate_runout\", \"duration_s\": 1}"
                           "\n  ]\n}\n";
  const auto r = run_ambd("run --config " + repo_path("config/ambd_compound.json") + " --script " +
                          script.string() + " --state-dir " + (dir / "state").string() +
                          " --log-dir " + (dir / "log").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("script.json:4:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not an operator command"), std::string::npos) << r.output;
  // Nothing was energised: the daemon stopped before its loop ran.
  EXPECT_EQ(r.output.find("levitating"), std::string::npos) << r.output;
}

TEST(RunScriptCli, AnUnknownCommandKeyIsAnError) {
  const fs::path dir = fresh_dir("unknown_key");
  const fs::path script = dir / "script.json";
  std::ofstream(script) << "{\"commands\": [{\"t_s\": 0, \"command\": \"levitate\", "
                           "\"ramp\": 1}]}\n";
  const auto r = run_ambd("run --script " + script.string() + " --state-dir " +
                          (dir / "state").string() + " --log-dir " + (dir / "log").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("ramp"), std::string::npos) << r.output;
}

}  // namespace
