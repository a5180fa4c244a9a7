#pragma once
// The daemon as the web API tests run it: `ambd run` in the background on the sim rig on an
// ephemeral port (its output in a file, SIGTERM at the end), and a real HTTP client (ambd ctl's,
// Boost.Beast) for one request per connection.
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

#include <gtest/gtest.h>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "web/http_client.hpp"

namespace ambd::test {

namespace fs = std::filesystem;
namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;
using namespace std::chrono_literals;

struct Reply {
  int status = 0;
  std::string body;
  [[nodiscard]] nlohmann::json json() const { return nlohmann::json::parse(body); }
};

// One request on its own connection (ambd ctl's client); a client-side timeout turns a stalled
// server into a failed request (status 0) rather than a hung test.
inline Reply request(int port, http::verb method, const std::string& target,
                     const std::string& body = "", const std::string& token = "") {
  const auto a = ambd::web::http_request("127.0.0.1", port, std::string(http::to_string(method)),
                                         target, body, token, 5.0);
  return Reply{a.status, a.body};
}

inline Reply status(int port) {
  return request(port, http::verb::get, "/api/v1/status");
}
inline Reply command(int port, const std::string& body, const std::string& token) {
  return request(port, http::verb::post, "/api/v1/commands", body, token);
}

// The daemon in the background, its output in a file; SIGTERM (land, exit 0) at the end.
class Daemon {
 public:
  /// extra_args: more of `ambd run`'s options ("--script FILE").
  Daemon(const fs::path& dir, const std::string& config, const std::string& extra_args = "")
      : dir_(dir) {
    out_ = dir / "out.txt";
    pid_ = fork();
    if (pid_ == 0) {
      const std::string cmd = std::string(AMBD_BINARY) + " run --config " + config +
                              " --web-port 0 --duration-s 60 --log-dir " + (dir / "log").string() +
                              " --state-dir " + (dir / "state").string() + " " + extra_args +
                              " > " + out_.string() + " 2>&1";
      execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 200 && port_ == 0; ++i) {
      std::this_thread::sleep_for(50ms);
      const std::string text = output();
      const std::string key = "listening on http://127.0.0.1:";
      if (const auto at = text.find(key); at != std::string::npos) {
        port_ = std::atoi(text.c_str() + at + key.size());
      }
    }
  }
  ~Daemon() {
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
  int stop() {
    kill(pid_, SIGTERM);
    int st = 0;
    waitpid(pid_, &st, 0);
    waited_ = true;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }

 private:
  fs::path dir_;
  fs::path out_;
  pid_t pid_ = -1;
  int port_ = 0;
  bool waited_ = false;
};

inline std::string config_with_web(const fs::path& dir, const nlohmann::json& web,
                                   const std::string& base = "config/ambd.json") {
  nlohmann::json cfg = ambd::test::read_shipped_json(base);
  cfg["web"] = web;
  const fs::path p = dir / "ambd.json";
  ambd::test::write_json_file(p, cfg);
  return p.string();
}

// The loop is running: its period count moves on between two looks.
inline void expect_loop_runs(int port) {
  const auto a = status(port).json()["loop"]["periods"].get<std::uint64_t>();
  std::this_thread::sleep_for(60ms);
  const Reply b = status(port);
  ASSERT_EQ(b.status, 200);
  EXPECT_GT(b.json()["loop"]["periods"].get<std::uint64_t>(), a);
  EXPECT_TRUE(b.json()["loop"]["running"].get<bool>());
}

inline std::string state_of(int port) {
  return status(port).json()["state"].get<std::string>();
}

inline bool wait_for_state(int port, const std::string& want) {
  for (int i = 0; i < 100; ++i) {
    if (state_of(port) == want) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

}  // namespace ambd::test
