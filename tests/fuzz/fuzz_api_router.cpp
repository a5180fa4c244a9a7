// Fuzz target: the request router, web::Api::handle, as the server calls it, with a context
// the fuzzer builds: the real command inbox (drained and answered as the main thread does),
// status board, an event log, a capture folder (one capture, a secret file beside the folder
// and a symlink to it), the trip-capture ring's inbox served from a real TripCapture, the
// real command-body reader. Input: one byte for the method, one for the client address, one
// for the token (none, right, wrong), the target up to '\n', the rest the body.
// Every request is answered exactly once, with a status the API documents, a JSON body
// where it says JSON, and never the secret (nothing outside the capture folder).
#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "control/controllers/compensation_control.hpp"
#include "daemon/records/trip_capture.hpp"
#include "daemon/rt/event_queue.hpp"
#include "fuzz_rig.hpp"
#include "web/api.hpp"
#include "web/capture_inbox.hpp"
#include "web/command_request.hpp"

namespace {

namespace fs = std::filesystem;
using namespace ambd;

constexpr const char* kToken = "0123456789abcdef0123456789abcdef";
// Capitals only: no JSON escape of the target's bytes (\t, \n, \u001f: lower case) can make
// it up in an echo.
constexpr const char* kSecret = "QSECRETOUTSIDETHECAPTUREFOLDERQ";

struct Rig {
  fs::path dir = fs::temp_directory_path() / ("ambd_fuzz_api_" + std::to_string(getpid()));
  web::CommandInbox commands{8};
  daemon::CommandQueue queue;
  web::StatusBoard board{10000.0};
  web::CaptureInbox ring_requests{2};
  daemon::TripCapture ring{10000.0, 0.01, 0.0};
  std::unique_ptr<web::Api> api;

  Rig() {
    fs::create_directories(dir / "log");
    std::ofstream(dir / "secret.csv") << kSecret << "\n";
    std::ofstream(dir / "log" / "trip-20261213T073000.123Z-zone_d.csv") << "t_s,seq\n0,1\n";
    std::error_code ec;
    fs::create_symlink(dir / "secret.csv", dir / "log" / "trip-20261213T073001.000Z-zone_d.csv",
                       ec);
    std::ofstream(dir / "log" / "events.jsonl")
        << "{\"type\":\"daemon_start\"}\n{\"type\":\"x\"}\n";
    for (std::uint64_t k = 0; k < 50; ++k) {
      daemon::TelemetryRecord r;
      r.seq = k;
      r.t_s = 1e-4 * static_cast<double>(k);
      ring.push(r);
    }
    auto& cfg = fuzz::shipped_config();
    const auto* compensation =
        dynamic_cast<const control::CompensationControl*>(cfg.controller.get());
    const plant::Plant& plant = *cfg.plant;
    api = std::make_unique<web::Api>(
        web::ApiContext{commands,
                        board,
                        dir / "log" / "events.jsonl",
                        {"x", "y"},
                        kToken,
                        true,
                        std::chrono::milliseconds(1000),
                        [&plant, compensation](std::string_view body) {
                          return web::read_command_request(body, plant, compensation);
                        },
                        [](const nlohmann::ordered_json& f) {
                          if (!f.contains("status"))
                            std::abort();  // every audit line says how it ended
                        },
                        [] { return std::size_t{1}; },
                        web::CaptureSource{dir / "log", &ring_requests, 0.01},
                        {}});
  }
};

// The main thread's side: the commands into the loop's queue and a reply to each, the ring's
// windows.
void main_thread(Rig& rig) {
  rig.commands.drain_into(rig.queue);
  supervisor::OperatorCommand c;
  while (rig.queue.try_pop(c)) {
    (void)rig.commands.deliver(
        supervisor::CommandReply{c.id, c.type, c.id % 2 == 0, supervisor::Reason::kNone});
  }
  rig.ring_requests.serve([&](double s) {
    const double newest = rig.ring.newest_t_s();
    return rig.ring.window(newest - s, newest);
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Rig rig;
  if (size < 3) return 0;
  static const char* const kMethods[] = {"GET",   "POST", "PUT",     "DELETE",
                                         "PATCH", "HEAD", "OPTIONS", "get"};
  web::ApiRequest request;
  request.method = kMethods[data[0] % 8];
  request.client = "10.0.0." + std::to_string(data[1]);
  switch (data[2] % 3) {
    case 0:
      break;
    case 1:
      request.authorization = std::string("Bearer ") + kToken;
      break;
    default:
      request.authorization = "Bearer wrong";
  }
  const std::string_view rest(reinterpret_cast<const char*>(data) + 3, size - 3);
  const std::size_t nl = rest.find('\n');
  request.target = std::string(rest.substr(0, nl));
  if (nl != std::string_view::npos) request.body = std::string(rest.substr(nl + 1));

  int answers = 0;
  web::ApiResponse answer;
  rig.api->handle(request, [&](web::ApiResponse r) {
    ++answers;
    answer = std::move(r);
  });
  main_thread(rig);
  if (answers != 1) std::abort();
  static const std::set<int> kDocumented{200, 202, 400, 401, 404, 405, 409, 429, 503, 504};
  if (kDocumented.count(answer.status) == 0) std::abort();
  // (An error may echo the path or a key it was given: only a secret it was not given counts.)
  if (answer.body.find(kSecret) != std::string::npos &&
      request.target.find(kSecret) == std::string::npos &&
      request.body.find(kSecret) == std::string::npos) {
    std::abort();
  }
  if (answer.content_type == "application/json") {
    const auto j = nlohmann::json::parse(answer.body, nullptr, false);
    if (j.is_discarded()) std::abort();
    // An error says why; a refusal by the supervisor (409) says its reason.
    if (answer.status >= 400 && !j.contains(answer.status == 409 ? "reason" : "error")) {
      std::abort();
    }
  }
  return 0;
}
