#pragma once
// Helpers for tests that drive the real `ambd` binary: run it, and read and write the JSON files
// it takes and gives.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/repo_path.hpp"

namespace ambd::test {

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

/// A shell command (e.g. openssl), stdout and stderr together.
inline CliRun run_command(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  CliRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) r.output += buf;
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline CliRun run_ambd(const std::string& args) {
  return run_command(std::string(AMBD_BINARY) + " " + args);
}

/// A file in this process's scratch directory (created on first use; per process, so that
/// concurrent test runs, e.g. from several worktrees, do not share files).
inline std::filesystem::path scratch_path(const std::string& dir, const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / (dir + "_" + std::to_string(getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}

/// An empty directory in this process's scratch directory (emptied if a run left it).
inline std::filesystem::path fresh_scratch_dir(const std::string& dir, const std::string& name) {
  const std::filesystem::path d = scratch_path(dir, name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline nlohmann::json read_json_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

inline void write_json_file(const std::filesystem::path& p, const nlohmann::json& j) {
  std::ofstream(p) << j.dump(2);
}

}  // namespace ambd::test
