#pragma once
// `ambd run` in the background for the web API tests: its own process (so /proc/<pid> is the
// daemon's), an ephemeral port read from its "listening on" line, its output in a file; SIGKILL
// if a test ends before stop() (SIGTERM: land, exit).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace ambd::test {

class WebDaemon {
 public:
  /// extra: more `ambd run` arguments; scheme: "http", or "https" with web.tls.
  WebDaemon(const std::filesystem::path& dir, const std::string& config,
            const std::string& extra = "", const std::string& scheme = "http")
      : dir_(dir), out_(dir / "out.txt") {
    pid_ = fork();
    if (pid_ == 0) {
      const std::string cmd = "exec " + std::string(AMBD_BINARY) + " run --config " + config +
                              " --web-port 0 --duration-s 90 --log-dir " + (dir / "log").string() +
                              " --state-dir " + (dir / "state").string() + " " + extra + " > " +
                              out_.string() + " 2>&1";
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    const std::string key = "listening on " + scheme + "://127.0.0.1:";
    for (int i = 0; i < 200 && port_ == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const std::string text = output();
      if (const auto at = text.find(key); at != std::string::npos) {
        port_ = std::atoi(text.c_str() + at + key.size());
      }
    }
  }
  WebDaemon(const WebDaemon&) = delete;
  WebDaemon& operator=(const WebDaemon&) = delete;
  ~WebDaemon() {
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] std::string output() const {
    std::ifstream in(out_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  [[nodiscard]] std::string token() const {
    std::ifstream in(dir_ / "state" / "web-token");
    std::string t;
    in >> t;
    return t;
  }
  /// The daemon's resident set [kB] (VmRSS), -1 if unknown.
  [[nodiscard]] long rss_kb() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
    }
    return -1;
  }
  /// SIGTERM, then its exit code (-1: it did not exit normally).
  int stop() {
    kill(pid_, SIGTERM);
    int st = 0;
    waitpid(pid_, &st, 0);
    waited_ = true;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }

 private:
  std::filesystem::path dir_;
  std::filesystem::path out_;
  pid_t pid_ = -1;
  int port_ = 0;
  bool waited_ = false;
};

}  // namespace ambd::test
