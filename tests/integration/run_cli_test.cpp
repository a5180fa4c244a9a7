// `ambd run` and `ambd check-config` driven as systemd or an operator runs them: the real
// binary on the sim rig, SIGTERM, exit codes and log lines.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include "tests/repo_path.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct CliRun {
  int exit_code = -1;
  std::string output;
};

CliRun run_ambd(const std::string& args) {
  const std::string cmd = std::string(AMBD_BINARY) + " " + args + " 2>&1";
  CliRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) r.output += buf;
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A child `ambd run ...` whose stderr we read line by line.
class Daemon {
 public:
  explicit Daemon(const std::vector<std::string>& args) {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDERR_FILENO);
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      std::vector<char*> argv;
      std::string bin = AMBD_BINARY;
      argv.push_back(bin.data());
      std::vector<std::string> copy = args;
      for (auto& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(bin.c_str(), argv.data());
      _exit(127);
    }
    close(fds[1]);
    out_ = fdopen(fds[0], "r");
  }
  ~Daemon() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      (void)wait_exit();
    }
    if (out_ != nullptr) fclose(out_);
  }
  // Reads until a line containing text appears (true) or the output ends (false).
  bool wait_for(const std::string& text) {
    char buf[4096];
    while (out_ != nullptr && std::fgets(buf, sizeof buf, out_) != nullptr) {
      output += buf;
      if (std::string(buf).find(text) != std::string::npos) return true;
    }
    return false;
  }
  void signal(int sig) { kill(pid_, sig); }
  // Closes our end of the daemon's stderr/stdout pipe: its next log line meets EPIPE.
  void close_output() {
    if (out_ != nullptr) fclose(out_);
    out_ = nullptr;
  }
  int wait_exit() {
    char buf[4096];
    while (out_ != nullptr && std::fgets(buf, sizeof buf, out_) != nullptr) output += buf;
    int status = 0;
    waitpid(pid_, &status, 0);
    reaped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string output;

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  FILE* out_ = nullptr;
};

TEST(RunCli, LevitatesThenLandsOnSigtermAndExitsZero) {
  // --duration-s bounds the run should the signal be lost; it is far beyond the test's steps.
  Daemon d({"run", "--config", ambd::test::repo_path("config/ambd.json"), "--levitate",
            "--duration-s", "20"});
  ASSERT_TRUE(d.wait_for("state levitated")) << d.output;
  // Stay levitated for a second on the sim rig, then ask it to stop.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const auto signalled = Clock::now();
  d.signal(SIGTERM);
  const int code = d.wait_exit();
  const double exit_after_s = std::chrono::duration<double>(Clock::now() - signalled).count();
  EXPECT_EQ(code, 0) << d.output;
  EXPECT_LT(exit_after_s, 2.5) << d.output;  // the documented 2 s bound, plus process exit
  EXPECT_NE(d.output.find("SIGTERM: landing"), std::string::npos) << d.output;
  EXPECT_NE(d.output.find("state landing"), std::string::npos) << d.output;
  // The landing ended in idle; never faulted.
  EXPECT_NE(d.output.find("stopped: state idle"), std::string::npos) << d.output;
  EXPECT_EQ(d.output.find("state faulted"), std::string::npos) << d.output;
  // Every log line carries a journald priority.
  EXPECT_EQ(d.output.rfind("<", 0), 0u) << d.output;
  EXPECT_NE(d.output.find("wake-up latency p50"), std::string::npos) << d.output;
}

TEST(RunCli, DurationLimitLandsAndExitsZero) {
  Daemon d({"run", "--config", ambd::test::repo_path("config/ambd.json"), "--levitate",
            "--duration-s", "1"});
  const int code = d.wait_exit();
  EXPECT_EQ(code, 0) << d.output;
  EXPECT_NE(d.output.find("state levitated"), std::string::npos) << d.output;
  EXPECT_NE(d.output.find("duration reached: landing"), std::string::npos) << d.output;
  EXPECT_NE(d.output.find("stopped: state idle"), std::string::npos) << d.output;
}

TEST(RunCli, SighupLandsLikeSigterm) {
  Daemon d({"run", "--config", ambd::test::repo_path("config/ambd.json"), "--levitate",
            "--duration-s", "20"});
  ASSERT_TRUE(d.wait_for("state levitated")) << d.output;
  d.signal(SIGHUP);
  const int code = d.wait_exit();
  EXPECT_EQ(code, 0) << d.output;
  EXPECT_NE(d.output.find("SIGHUP: landing"), std::string::npos) << d.output;
  EXPECT_NE(d.output.find("stopped: state idle"), std::string::npos) << d.output;
}

TEST(RunCli, AClosedLogPipeDoesNotKillTheDaemon) {
  Daemon d({"run", "--config", ambd::test::repo_path("config/ambd.json"), "--levitate",
            "--duration-s", "20"});
  ASSERT_TRUE(d.wait_for("state levitated")) << d.output;
  d.close_output();             // the log's reader is gone: SIGPIPE by default on the next line
  d.signal(SIGTERM);            // its landing logs lines into the closed pipe
  EXPECT_EQ(d.wait_exit(), 0);  // -1: killed by a signal
}

TEST(RunCli, SecondSignalStopsAtOnce) {
  Daemon d({"run", "--config", ambd::test::repo_path("config/ambd.json"), "--levitate",
            "--duration-s", "20"});
  ASSERT_TRUE(d.wait_for("state levitated")) << d.output;
  d.signal(SIGTERM);
  ASSERT_TRUE(d.wait_for("SIGTERM: landing")) << d.output;
  d.signal(SIGINT);
  const int code = d.wait_exit();
  EXPECT_EQ(code, 1) << d.output;
  EXPECT_NE(d.output.find("second SIGINT: coils off now"), std::string::npos) << d.output;
}

TEST(CheckConfigCli, DefaultConfigIsValid) {
  const CliRun r = run_ambd("check-config " + ambd::test::repo_path("config/ambd.json"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(": ok"), std::string::npos) << r.output;
}

// The first three lines of a config in a scratch folder: its plant and controller files by
// absolute path (a relative one would resolve against the scratch folder).
std::string config_head() {
  return "{\n  \"plant\": {\"model\": \"A\", \"params\": \"" +
         ambd::test::repo_path("config/plants/paper_a.json") + "\"},\n  \"controller\": \"" +
         ambd::test::repo_path("config/controllers/pid_paper_a.json") + "\",\n";
}

TEST(CheckConfigCli, UnknownKeyExitsTwoNamingLineAndKey) {
  const fs::path p = fs::temp_directory_path() / "ambd_run_cli_bad.json";
  std::ofstream(p) << config_head() +
                          "  \"rt\": {\"cpu\": -1,\n"
                          "         \"priorty\": 80}\n"
                          "}\n";
  const CliRun r = run_ambd("check-config " + p.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(p.string() + ":5:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("priorty"), std::string::npos) << r.output;
}

TEST(CheckConfigCli, OutOfRangeValueExitsTwo) {
  const fs::path p = fs::temp_directory_path() / "ambd_run_cli_range.json";
  std::ofstream(p) << config_head() +
                          "  \"rt\": {\"priority\": 150}\n"
                          "}\n";
  const CliRun r = run_ambd("check-config " + p.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(p.string() + ":4:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("priority"), std::string::npos) << r.output;
  // run validates the same way, before anything is energised.
  const CliRun run = run_ambd("run --config " + p.string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
}

}  // namespace
