// The daemon's records through the real binary: two `ambd run --levitate --duration-s 1` with
// one state directory count two starts and accumulate the levitated time; the event log holds
// the transitions as JSON lines; a corrupt counters file stops the start with exit 2.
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
using ambd::test::run_ambd;

const std::string kConfig = ambd::test::repo_path("config/ambd.json");

fs::path fresh_dir(const std::string& name) {
  return ambd::test::fresh_scratch_dir("ambd_records_cli", name);
}

std::vector<nlohmann::json> event_lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(nlohmann::json::parse(line));  // throws on a line that is not JSON
  }
  return lines;
}

bool has_transition(const std::vector<nlohmann::json>& lines, const std::string& from,
                    const std::string& to) {
  for (const auto& j : lines) {
    if (j["type"] == "transition" && j["from"] == from && j["to"] == to) return true;
  }
  return false;
}

TEST(RecordsCli, TwoRunsCountTwoStartsAndAccumulateLevitatedTime) {
  const fs::path dir = fresh_dir("two_runs");
  const std::string dirs =
      " --state-dir " + (dir / "state").string() + " --log-dir " + (dir / "log").string();
  const auto first = run_ambd("run --config " + kConfig + " --levitate --duration-s 1" + dirs);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const nlohmann::json c1 = ambd::test::read_json_file(dir / "state" / "counters.json");
  EXPECT_EQ(c1["starts"], 1) << c1;
  EXPECT_EQ(c1["landings"], 1) << c1;
  EXPECT_EQ(c1["touchdowns"], 0) << c1;
  EXPECT_EQ(c1["airborne"], false) << c1;
  // Coils on from the levitate command to the end of the landing ramp: about the 1 s run.
  const double lev1_s = c1["levitated_s"].get<double>();
  EXPECT_GT(lev1_s, 0.7) << c1;
  EXPECT_LT(lev1_s, 2.0) << c1;

  const auto second = run_ambd("run --config " + kConfig + " --levitate --duration-s 1" + dirs);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  const nlohmann::json c2 = ambd::test::read_json_file(dir / "state" / "counters.json");
  EXPECT_EQ(c2["starts"], 2) << c2;
  EXPECT_EQ(c2["landings"], 2) << c2;
  const double lev2_s = c2["levitated_s"].get<double>();
  EXPECT_GT(lev2_s - lev1_s, 0.7) << c2;
  EXPECT_LT(lev2_s - lev1_s, 2.0) << c2;

  const auto lines = event_lines(dir / "log" / "events.jsonl");
  int starts = 0, stops = 0;
  for (const auto& j : lines) {
    ASSERT_TRUE(j.contains("t_s") && j.contains("time") && j.contains("type")) << j;
    EXPECT_EQ(j["time"].get<std::string>().back(), 'Z') << j;
    if (j["type"] == "daemon_start") ++starts;
    if (j["type"] == "daemon_stop") {
      ++stops;
      EXPECT_EQ(j["exit_code"], 0) << j;
    }
  }
  EXPECT_EQ(starts, 2);
  EXPECT_EQ(stops, 2);
  EXPECT_TRUE(has_transition(lines, "idle", "levitating"));
  EXPECT_TRUE(has_transition(lines, "levitating", "levitated"));
  EXPECT_TRUE(has_transition(lines, "levitated", "landing"));
  EXPECT_TRUE(has_transition(lines, "landing", "idle"));
  bool accepted = false;
  for (const auto& j : lines) {
    if (j["type"] == "command_reply" && j["command"] == "levitate" && j["accepted"] == true) {
      accepted = true;
    }
  }
  EXPECT_TRUE(accepted);
}

TEST(RecordsCli, SystemdDirectoryVariablesAreUsed) {
  const fs::path dir = fresh_dir("systemd_env");
  const std::string env = "LOGS_DIRECTORY=" + (dir / "logs").string() +
                          " STATE_DIRECTORY=" + (dir / "lib").string() + " ";
  const std::string cmd = env + AMBD_BINARY + " run --config " + kConfig + " --duration-s 0.2 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::exists(dir / "logs" / "events.jsonl"));
  EXPECT_TRUE(fs::exists(dir / "lib" / "counters.json"));
}

// A real trip without fault injection: a current limit too low to lift the rotor saturates
// the amplifier past its dwell, and the supervisor trips to landing.
TEST(RecordsCli, TripInTheDaemonWritesTheCaptureTheEventLogNames) {
  const fs::path dir = fresh_dir("trip");
  nlohmann::json cfg = ambd::test::read_shipped_json("config/ambd.json");
  cfg["limiter"]["current_limit_A"] = 0.2;
  cfg["records"] = {{"log_dir", (dir / "log").string()},
                    {"state_dir", (dir / "state").string()},
                    {"trip_capture_s", 2.0},
                    {"trip_capture_after_s", 0.1}};
  ambd::test::write_json_file(dir / "trip.json", cfg);
  const auto r =
      run_ambd("run --levitate --duration-s 1.5 --config " + (dir / "trip.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;  // stopped in order, in faulted
  ASSERT_NE(r.output.find("levitating -> landing: saturation"), std::string::npos) << r.output;

  std::string capture;
  double trip_t_s = 0.0;
  bool written = false;
  for (const auto& j : event_lines(dir / "log" / "events.jsonl")) {
    if (j["type"] == "transition" && j.value("trip", false)) {
      EXPECT_EQ(j["reason"], "saturation") << j;
      capture = j["capture"].get<std::string>();
      trip_t_s = j["t_s"].get<double>();
    }
    if (j["type"] == "trip_capture" && j["file"] == capture) written = true;
  }
  ASSERT_FALSE(capture.empty());
  EXPECT_TRUE(written);
  std::ifstream in(dir / "log" / capture);
  std::string header;
  ASSERT_TRUE(std::getline(in, header)) << capture;
  EXPECT_EQ(header,
            "t_s,seq,x0_m,x1_m,i_ref0_A,i_ref1_A,i0_A,i1_A,speed_hz,angle_rad,once_per_rev,state,"
            "mode");
  // Every period from the start (the trip came within 2 s) to 0.1 s past the trip: the rig's
  // sample numbers without a gap (loop time can jump over deadlines an overrun skipped).
  std::size_t rows = 0;
  std::string row, first, last;
  while (std::getline(in, row)) {
    if (rows++ == 0) first = row;
    last = row;
  }
  ASSERT_GT(rows, 1000u);
  auto field = [](const std::string& line, int k) {
    std::size_t at = 0;
    for (int i = 0; i < k; ++i) at = line.find(',', at) + 1;
    return std::stod(line.substr(at, line.find(',', at) - at));
  };
  EXPECT_LT(field(first, 0), 0.01) << first;
  EXPECT_NEAR(field(last, 0), trip_t_s + 0.1, 2e-3) << last;
  EXPECT_DOUBLE_EQ(field(last, 1) - field(first, 1) + 1.0, static_cast<double>(rows));
  EXPECT_NE(last.find(",landing,pid"), std::string::npos) << last;  // the trip's reaction

  const nlohmann::json counters = ambd::test::read_json_file(dir / "state" / "counters.json");
  EXPECT_EQ(counters["trips"], 1) << counters;
  EXPECT_EQ(counters["touchdowns"], 0) << counters;  // a trip landing, not a drop
}

// `ambd run --levitate` in the background, then the signals of script ($pid is the daemon);
// returns the daemon's exit status as the shell saw it (128 + N for a signal N).
int run_then(const fs::path& dir, const std::string& script) {
  const std::string cmd = std::string("sh -c '") + AMBD_BINARY + " run --config " + kConfig +
                          " --levitate --duration-s 20 --state-dir " + (dir / "state").string() +
                          " --log-dir " + (dir / "log").string() + " > " +
                          (dir / "out.txt").string() + " 2>&1 & pid=$!; " + script + "; wait $pid'";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(RecordsCli, KillNineInTheAirIsCountedAsATouchdownAtTheNextStart) {
  const fs::path dir = fresh_dir("kill9");
  EXPECT_EQ(run_then(dir, "sleep 1; kill -9 $pid"), 128 + 9);
  const nlohmann::json crashed = ambd::test::read_json_file(dir / "state" / "counters.json");
  EXPECT_EQ(crashed["airborne"], true) << crashed;
  EXPECT_EQ(crashed["starts"], 1) << crashed;

  const auto next = run_ambd("run --config " + kConfig + " --duration-s 0.2 --state-dir " +
                             (dir / "state").string() + " --log-dir " + (dir / "log").string());
  ASSERT_EQ(next.exit_code, 0) << next.output;
  EXPECT_NE(next.output.find("counted as a touchdown"), std::string::npos) << next.output;
  const nlohmann::json after = ambd::test::read_json_file(dir / "state" / "counters.json");
  EXPECT_EQ(after["touchdowns"], 1) << after;
  EXPECT_EQ(after["airborne"], false) << after;
  bool flagged = false;
  for (const auto& j : event_lines(dir / "log" / "events.jsonl")) {
    if (j["type"] == "daemon_start" && j["previous_run_ended_airborne"] == true) flagged = true;
  }
  EXPECT_TRUE(flagged);
}

TEST(RecordsCli, SecondSignalDuringTheLandingIsATouchdown) {
  const fs::path dir = fresh_dir("forced");
  // The landing ramp takes 0.3 s: the second signal cuts it.
  EXPECT_EQ(run_then(dir, "sleep 1; kill -TERM $pid; sleep 0.05; kill -INT $pid"), 1);
  const nlohmann::json c = ambd::test::read_json_file(dir / "state" / "counters.json");
  EXPECT_EQ(c["touchdowns"], 1) << c;
  EXPECT_EQ(c["landings"], 0) << c;
  EXPECT_EQ(c["airborne"], false) << c;
  const auto lines = event_lines(dir / "log" / "events.jsonl");
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back()["type"], "daemon_stop");
  EXPECT_EQ(lines.back()["exit_code"], 1);
}

TEST(RecordsCli, UnknownRecordsKeyIsAConfigError) {
  const fs::path dir = fresh_dir("bad_key");
  nlohmann::json cfg = ambd::test::read_shipped_json("config/ambd.json");
  cfg["records"] = {{"log_dir", "x"}, {"trip_captue_s", 2.0}};
  ambd::test::write_json_file(dir / "bad.json", cfg);
  const auto r = run_ambd("check-config " + (dir / "bad.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/records/trip_captue_s"), std::string::npos) << r.output;
}

TEST(RecordsCli, CorruptCountersFileRefusesToStart) {
  const fs::path dir = fresh_dir("corrupt");
  fs::create_directories(dir / "state");
  const fs::path counters = dir / "state" / "counters.json";
  std::ofstream(counters) << "{\"format\": \"ambd-counters-1\", \"levitated_s\": 36";
  const auto r = run_ambd("run --config " + kConfig + " --levitate --duration-s 1 --state-dir " +
                          (dir / "state").string() + " --log-dir " + (dir / "log").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(counters.string()), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("state levitating"), std::string::npos) << r.output;
  // Not reset: the file is as it was.
  std::ifstream in(counters);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text, "{\"format\": \"ambd-counters-1\", \"levitated_s\": 36");
}

}  // namespace
