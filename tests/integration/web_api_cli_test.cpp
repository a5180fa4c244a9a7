// The web API against the real daemon: `ambd run` on the sim rig on an ephemeral port, driven
// by a real HTTP client (Boost.Beast's). Status; levitate -> 202 and levitated; a refused
// command -> 409 with the supervisor's reason; no or a wrong token -> 401 and nothing changed;
// malformed JSON, unknown key, wrong type, oversize body -> 400/413; 404/405; a slow client
// (half a header, then nothing) does not hold up another client's request and is dropped at
// the read timeout; after each bad input the loop still runs; every write attempt is in the
// event log; repeated bad tokens -> 429; a non-loopback address without allow_plain_http
// does not start.
#include <signal.h>
#include <sys/stat.h>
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
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "web/http_client.hpp"
#include "web_daemon.hpp"

namespace {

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
Reply request(int port, http::verb method, const std::string& target, const std::string& body = "",
              const std::string& token = "") {
  const auto a = ambd::web::http_request("127.0.0.1", port, std::string(http::to_string(method)),
                                         target, body, token, 5.0);
  return Reply{a.status, a.body};
}

Reply status(int port) {
  return request(port, http::verb::get, "/api/v1/status");
}
Reply command(int port, const std::string& body, const std::string& token) {
  return request(port, http::verb::post, "/api/v1/commands", body, token);
}

using Daemon = ambd::test::WebDaemon;

std::string config_with_web(const fs::path& dir, const nlohmann::json& web) {
  nlohmann::json cfg = ambd::test::read_shipped_json("config/ambd.json");
  cfg["web"] = web;
  const fs::path p = dir / "ambd.json";
  ambd::test::write_json_file(p, cfg);
  return p.string();
}

// The loop is running: its period count moves on between two looks.
void expect_loop_runs(int port) {
  const auto a = status(port).json()["loop"]["periods"].get<std::uint64_t>();
  std::this_thread::sleep_for(60ms);
  const Reply b = status(port);
  ASSERT_EQ(b.status, 200);
  EXPECT_GT(b.json()["loop"]["periods"].get<std::uint64_t>(), a);
  EXPECT_TRUE(b.json()["loop"]["running"].get<bool>());
}

std::string state_of(int port) {
  return status(port).json()["state"].get<std::string>();
}

bool wait_for_state(int port, const std::string& want) {
  for (int i = 0; i < 100; ++i) {
    if (state_of(port) == want) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

TEST(WebApiCli, StatusCommandsErrorsAndTheLoopKeepsRunning) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_web_cli", "main");
  Daemon d(dir, config_with_web(dir, {{"read_timeout_s", 1.0}}));
  const int port = d.port();
  ASSERT_GT(port, 0) << d.output();
  const std::string token = d.token();
  ASSERT_EQ(token.size(), 64u);
  struct stat st {};
  ASSERT_EQ(stat((dir / "state" / "web-token").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);

  const Reply s = status(port);
  ASSERT_EQ(s.status, 200) << s.body;
  EXPECT_EQ(s.json()["state"], "idle");
  EXPECT_EQ(s.json()["loop"]["control_rate_hz"], 10000.0);
  EXPECT_TRUE(s.json()["snapshot"].contains("time"));
  expect_loop_runs(port);

  // No token, a wrong one: 401, and the rotor stays down.
  EXPECT_EQ(command(port, R"({"command": "levitate"})", "").status, 401);
  EXPECT_EQ(command(port, R"({"command": "levitate"})", token + "x").status, 401);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(state_of(port), "idle");
  EXPECT_EQ(status(port).json()["loop_counters"]["commands_taken"], 0);

  // Bad bodies: 400 with the reason, 413 over 16 KiB; nothing reaches the loop.
  const Reply malformed = command(port, R"({"command": )", token);
  EXPECT_EQ(malformed.status, 400);
  EXPECT_NE(malformed.json()["error"].get<std::string>().find("invalid JSON"), std::string::npos);
  const Reply unknown_key = command(port, R"({"command": "land", "speed": 3})", token);
  EXPECT_EQ(unknown_key.status, 400);
  EXPECT_NE(unknown_key.json()["error"].get<std::string>().find("/speed"), std::string::npos);
  const Reply unknown_command = command(port, R"({"command": "fly"})", token);
  EXPECT_EQ(unknown_command.status, 400) << unknown_command.body;
  const Reply wrong_type = command(port, R"({"command": "set_speed", "speed_hz": "fast"})", token);
  EXPECT_EQ(wrong_type.status, 400);
  EXPECT_NE(wrong_type.json()["error"].get<std::string>().find("speed_hz"), std::string::npos);
  EXPECT_EQ(command(port, "[1, 2]", token).status, 400);
  const std::string big = R"({"command": "land", "pad": ")" + std::string(17000, 'a') + "\"}";
  EXPECT_EQ(command(port, big, token).status, 413);
  EXPECT_EQ(request(port, http::verb::get, "/api/v1/nothing").status, 404);
  // Bytes that are not UTF-8 in the path and the body: answered, not thrown on.
  EXPECT_EQ(request(port, http::verb::get, "/api/v1/\xff\xfe").status, 404);
  EXPECT_EQ(command(port, "{\"command\": \"land\", \"\xff\": 1}", token).status, 400);
  EXPECT_EQ(request(port, http::verb::delete_, "/api/v1/status").status, 405);
  EXPECT_EQ(request(port, http::verb::get, "/api/v1/commands").status, 405);
  EXPECT_EQ(request(port, http::verb::get, "/api/v1/events?since=x").status, 400);
  EXPECT_EQ(status(port).json()["loop_counters"]["commands_taken"], 0);
  EXPECT_EQ(state_of(port), "idle");
  expect_loop_runs(port);

  // Levitate: 202 with the loop's reply, then levitated.
  const Reply lev = command(port, R"({"command": "levitate"})", token);
  ASSERT_EQ(lev.status, 202) << lev.body;
  EXPECT_EQ(lev.json()["accepted"], true);
  EXPECT_EQ(lev.json()["command"], "levitate");
  EXPECT_TRUE(wait_for_state(port, "levitated")) << d.output();
  // Refused by the supervisor: 409 with its reason.
  const Reply again = command(port, R"({"command": "levitate"})", token);
  EXPECT_EQ(again.status, 409) << again.body;
  EXPECT_EQ(again.json()["reason"], "wrong_state");
  const Reply speed = command(port, R"({"command": "set_speed", "speed_hz": 5})", token);
  EXPECT_EQ(speed.status, 202) << speed.body;
  EXPECT_EQ(status(port).json()["loop_counters"]["commands_taken"], 3);

  // A slow client: half a header, then silence. Another client's request is answered
  // meanwhile; the slow one is dropped at the read timeout (1 s here).
  net::io_context io;
  tcp::socket slow(io);
  slow.connect(
      tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
  net::write(slow, net::buffer(std::string("GET /api/v1/status HTTP/1.1\r\nHost: x\r\n")));
  const Reply meanwhile = status(port);
  EXPECT_EQ(meanwhile.status, 200);
  EXPECT_EQ(meanwhile.json()["state"], "levitated");
  char byte = 0;
  beast::error_code ec;
  const std::size_t n = net::read(slow, net::buffer(&byte, 1), ec);  // until the server closes
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(ec, net::error::eof);
  expect_loop_runs(port);

  // Prometheus text and the event log.
  const Reply metrics = request(port, http::verb::get, "/metrics");
  EXPECT_EQ(metrics.status, 200);
  EXPECT_NE(metrics.body.find("ambd_state{state=\"levitated\"} 1"), std::string::npos)
      << metrics.body;
  EXPECT_NE(metrics.body.find("ambd_wakeup_latency_seconds{quantile=\"0.99\"}"), std::string::npos);
  EXPECT_NE(metrics.body.find("ambd_touchdowns_total 0"), std::string::npos);
  std::this_thread::sleep_for(100ms);  // the main thread flushes the log every 20 ms
  const Reply events = request(port, http::verb::get, "/api/v1/events?since=0");
  ASSERT_EQ(events.status, 200);
  const nlohmann::json ev = events.json();
  int audited_401 = 0, audited_202 = 0, audited_400 = 0, audited_413 = 0;
  bool levitated = false;
  for (const auto& e : ev["events"]) {
    if (e["type"] == "web_command") {
      EXPECT_EQ(e["client"], "127.0.0.1");
      audited_401 += e["status"] == 401;
      audited_202 += e["status"] == 202;
      audited_400 += e["status"] == 400;
      audited_413 += e["status"] == 413;
    }
    if (e["type"] == "transition" && e["to"] == "levitated") levitated = true;
  }
  EXPECT_EQ(audited_401, 2);
  EXPECT_EQ(audited_202, 2);
  EXPECT_EQ(audited_400, 6);
  EXPECT_EQ(audited_413, 1);
  EXPECT_TRUE(levitated);
  const auto next = ev["next"].get<std::uint64_t>();
  EXPECT_EQ(ev["count"].get<std::uint64_t>(), next);
  const Reply later =
      request(port, http::verb::get, "/api/v1/events?since=" + std::to_string(next));
  EXPECT_EQ(later.json()["since"], next);

  // Land through the API, then three more wrong tokens make five: this client is refused
  // (429), even with the right token, and the rotor stays as it was.
  EXPECT_EQ(command(port, R"({"command": "land"})", token).status, 202);
  EXPECT_TRUE(wait_for_state(port, "idle"));
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(command(port, R"({"command": "levitate"})", "nope").status, 401);
  EXPECT_EQ(command(port, R"({"command": "levitate"})", token).status, 429);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(state_of(port), "idle");
  expect_loop_runs(port);

  EXPECT_EQ(d.stop(), 0) << d.output();
}

// `ambd ctl`: the same API from a shell; its exit code follows the HTTP answer.
TEST(WebApiCli, CtlDrivesTheDaemonAndExitsByTheAnswer) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_web_cli", "ctl");
  Daemon d(dir, config_with_web(dir, nlohmann::json::object()));
  ASSERT_GT(d.port(), 0) << d.output();
  const std::string ctl = "ctl --port " + std::to_string(d.port()) + " --token-file " +
                          (dir / "state" / "web-token").string() + " ";
  const auto st = ambd::test::run_ambd(ctl + "status");
  ASSERT_EQ(st.exit_code, 0) << st.output;
  EXPECT_EQ(nlohmann::json::parse(st.output)["state"], "idle");
  const auto lev = ambd::test::run_ambd(ctl + "levitate");
  EXPECT_EQ(lev.exit_code, 0) << lev.output;
  EXPECT_TRUE(wait_for_state(d.port(), "levitated"));
  const auto again = ambd::test::run_ambd(ctl + "levitate");
  EXPECT_EQ(again.exit_code, 1) << again.output;  // 409
  EXPECT_NE(again.output.find("wrong_state"), std::string::npos) << again.output;
  EXPECT_EQ(ambd::test::run_ambd(ctl + "set-speed fast").exit_code, 2);
  EXPECT_EQ(ambd::test::run_ambd(ctl + "set-speed 4").exit_code, 0);
  const fs::path wrong = dir / "wrong-token";
  std::ofstream(wrong) << "0123456789abcdef0123\n";
  const auto refused = ambd::test::run_ambd("ctl --port " + std::to_string(d.port()) +
                                            " --token-file " + wrong.string() + " land");
  EXPECT_EQ(refused.exit_code, 3) << refused.output;  // 401
  EXPECT_EQ(state_of(d.port()), "levitated");
  EXPECT_EQ(ambd::test::run_ambd(ctl + "land").exit_code, 0);
  EXPECT_TRUE(wait_for_state(d.port(), "idle"));
  EXPECT_EQ(d.stop(), 0) << d.output();
  EXPECT_EQ(ambd::test::run_ambd(ctl + "status").exit_code, 4);  // nobody listening
}

// web.public_read false: reads need the token too.
TEST(WebApiCli, ReadsNeedTheTokenWithoutPublicRead) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_web_cli", "private");
  Daemon d(dir, config_with_web(dir, {{"public_read", false}}));
  ASSERT_GT(d.port(), 0) << d.output();
  EXPECT_EQ(status(d.port()).status, 401);
  EXPECT_EQ(request(d.port(), http::verb::get, "/metrics").status, 401);
  EXPECT_EQ(request(d.port(), http::verb::get, "/api/v1/events", "", "wrong-token").status, 401);
  const Reply ok = request(d.port(), http::verb::get, "/api/v1/status", "", d.token());
  EXPECT_EQ(ok.status, 200);
  EXPECT_EQ(ok.json()["state"], "idle");
  EXPECT_EQ(d.stop(), 0) << d.output();
}

TEST(WebApiCli, PlainHttpOffLoopbackNeedsItsFlag) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_web_cli", "plain");
  const std::string dirs =
      " --state-dir " + (dir / "state").string() + " --log-dir " + (dir / "log").string();
  const auto refused = ambd::test::run_ambd("run --duration-s 0.2 --web-port 0 --config " +
                                            config_with_web(dir, {{"address", "0.0.0.0"}}) + dirs);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("web.allow_plain_http"), std::string::npos) << refused.output;
  const auto allowed = ambd::test::run_ambd(
      "run --duration-s 0.2 --web-port 0 --config " +
      config_with_web(dir, {{"address", "0.0.0.0"}, {"allow_plain_http", true}}) + dirs);
  EXPECT_EQ(allowed.exit_code, 0) << allowed.output;
  EXPECT_NE(allowed.output.find("<4>ambd: web: plain HTTP on 0.0.0.0"), std::string::npos)
      << allowed.output;
  EXPECT_NE(allowed.output.find("(reads need the token)"), std::string::npos) << allowed.output;
}

}  // namespace
