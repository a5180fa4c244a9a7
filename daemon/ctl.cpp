#include "daemon/ctl.hpp"

#include <cstdlib>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "web/http_client.hpp"

namespace ambd::daemon {
namespace {

constexpr int kUsage = 2;

std::string token_path(const CtlOptions& o) {
  if (!o.token_file.empty()) return o.token_file;
  const char* state = std::getenv("STATE_DIRECTORY");
  if (state != nullptr && *state != '\0') {
    const std::string first(state, std::string(state).find(':') == std::string::npos
                                       ? std::string(state).size()
                                       : std::string(state).find(':'));
    return first + "/web-token";
  }
  return "var/lib/web-token";
}

// The token if the file can be read (a read may need it too), empty otherwise.
std::string read_token(const std::string& path) {
  std::ifstream in(path);
  std::string token;
  in >> token;
  return token;
}

int exit_code_of(int status) {
  if (status >= 200 && status < 300) return 0;
  if (status == 409) return 1;
  if (status == 401 || status == 429) return 3;
  if (status >= 400 && status < 500) return 2;
  return 4;
}

int usage(const std::string& why) {
  std::cerr << "ambd ctl: " << why
            << " (status, metrics, events [N], levitate, land, set-speed HZ, compensation on|off, "
               "calibrate-runout S, reset)\n";
  return kUsage;
}

}  // namespace

int run_ctl(const CtlOptions& o) {
  const auto& w = o.words;
  if (w.empty()) return usage("which command?");
  std::string method = "GET", target;
  nlohmann::json body;
  auto need = [&](std::size_t n) { return w.size() == n; };
  auto number = [&](const std::string& s, double& out) {
    try {
      std::size_t used = 0;
      out = std::stod(s, &used);
      return used == s.size();
    } catch (const std::exception&) {
      return false;
    }
  };
  const std::string& verb = w[0];
  if (verb == "status" && need(1)) {
    target = "/api/v1/status";
  } else if (verb == "metrics" && need(1)) {
    target = "/metrics";
  } else if (verb == "events" && (need(1) || need(2))) {
    target = "/api/v1/events?since=" + (need(2) ? w[1] : std::string("0"));
  } else if ((verb == "levitate" || verb == "land" || verb == "reset") && need(1)) {
    body = {{"command", verb}};
  } else if (verb == "set-speed" && need(2)) {
    double hz = 0.0;
    if (!number(w[1], hz)) return usage("set-speed HZ: not a number: " + w[1]);
    body = {{"command", "set_speed"}, {"speed_hz", hz}};
  } else if (verb == "calibrate-runout" && need(2)) {
    double s = 0.0;
    if (!number(w[1], s)) return usage("calibrate-runout S: not a number: " + w[1]);
    body = {{"command", "calibrate_runout"}, {"duration_s", s}};
  } else if (verb == "compensation" && need(2) && (w[1] == "on" || w[1] == "off")) {
    body = {{"command", w[1] == "on" ? "enable_compensation" : "disable_compensation"}};
  } else {
    return usage("not a command: " + verb + (w.size() > 1 ? " ..." : ""));
  }
  if (!body.is_null()) {
    method = "POST";
    target = "/api/v1/commands";
  }
  const std::string path = token_path(o);
  const std::string token = read_token(path);
  if (method == "POST" && token.empty()) {
    std::cerr << "ambd ctl: no token in " << path << " (--token-file)\n";
    return 3;
  }
  const web::HttpAnswer a = web::http_request(
      o.host, o.port, method, target, body.is_null() ? "" : body.dump(), token, o.timeout_s);
  if (a.status == 0) {
    std::cerr << "ambd ctl: " << a.error << "\n";
    return 4;
  }
  std::cout << a.body;
  if (!a.body.empty() && a.body.back() != '\n') std::cout << "\n";
  if (a.status >= 300) std::cerr << "ambd ctl: HTTP " << a.status << "\n";
  return exit_code_of(a.status);
}

}  // namespace ambd::daemon
