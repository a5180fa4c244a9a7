// The bad-input battery against the running daemon on the sim rig, with real HTTP clients
// (Beast's parser for every answer; raw bytes on the socket where the request itself is the
// bad input): every route with every error code it has (400 401 404 405 409 413 429 431 and
// malformed HTTP), malformed JSON, path traversal on the captures (encoded, doubled, a
// symlink out of the folder named as a capture), half-sent requests that hold only their
// own connection. After each one the loop is still running (its periods advance in
// /api/v1/status) and nothing changed: state, commands taken, counters, the capture list,
// the state folder's files; and no answer ever carries the token.
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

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
#include "web_daemon.hpp"

namespace {

using namespace ambd::test::web;
namespace net = boost::asio;
namespace beast = boost::beast;
using tcp = net::ip::tcp;

constexpr const char* kCapture = "trip-20261213T073000.123Z-zone_d.csv";
constexpr const char* kSymlinkOut = "trip-20261213T073001.000Z-zone_d.csv";

// Raw bytes on a connection of their own; the answer as Beast parses it (status 0: none
// within timeout_s, or the server closed without one).
Reply raw(int port, const std::string& bytes, double timeout_s = 5.0) {
  net::io_context io;
  beast::tcp_stream stream(io);
  stream.expires_after(std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)));
  beast::error_code ec;
  stream.connect(
      tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)), ec);
  if (ec) return {};
  net::write(stream.socket(), net::buffer(bytes), ec);
  if (ec) return {};
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res, ec);
  if (ec) return {};
  return Reply{static_cast<int>(res.result_int()), res.body()};
}

// What must not change under a bad input (the rotor stays idle throughout).
struct World {
  std::string state;
  nlohmann::json commands_taken;
  nlohmann::json counters;
  nlohmann::json captures;
  std::map<std::string, std::string> state_files;
  bool operator==(const World&) const = default;
};
void PrintTo(const World& w, std::ostream* os) {
  nlohmann::json files = nlohmann::json::object();
  for (const auto& [name, text] : w.state_files) files[name] = text.size();
  *os << nlohmann::json{{"state", w.state},
                        {"commands_taken", w.commands_taken},
                        {"counters", w.counters},
                        {"captures", w.captures},
                        {"state_files", files}}
             .dump();
}

World world_of(int port, const fs::path& state_dir) {
  World w;
  const nlohmann::json s = status(port).json();
  w.state = s["state"];
  w.commands_taken = s["loop_counters"]["commands_taken"];
  w.counters = s["counters"];
  w.captures = request(port, http::verb::get, "/api/v1/captures").json();
  for (const auto& e : fs::directory_iterator(state_dir)) {
    w.state_files[e.path().filename().string()] = file_text(e.path());
  }
  return w;
}

struct Case {
  std::string what;
  std::string bytes;  // the whole request, as sent
  int status;         // the answer's code
};

std::string req(const std::string& method, const std::string& target, const std::string& body = "",
                const std::string& token = "", const std::string& extra_headers = "") {
  std::string r = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
  if (!token.empty()) r += "Authorization: Bearer " + token + "\r\n";
  r += extra_headers;
  if (!body.empty() || method == "POST") {
    r +=
        "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  }
  return r + "\r\n" + body;
}

TEST(WebBadInputCli, EveryBadInputIsAnsweredAndChangesNothing) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_web_bad_input", "battery");
  Daemon d(dir, config_with_web(dir, {{"read_timeout_s", 3.0}}));
  const int port = d.port();
  ASSERT_GT(port, 0) << d.output();
  const std::string token = d.token();
  ASSERT_EQ(token.size(), 64u);
  // A capture of our own, and a symlink out of the folder (to the token) named as one.
  std::ofstream(dir / "log" / kCapture) << "t_s,seq\n0.1,1\n";
  fs::create_symlink(dir / "state" / "web-token", dir / "log" / kSymlinkOut);
  const fs::path state_dir = dir / "state";
  const World before = world_of(port, state_dir);
  ASSERT_EQ(before.state, "idle");
  ASSERT_EQ(before.captures["count"], 1) << before.captures.dump();

  const std::string cmd = "/api/v1/commands";
  const std::string cap = "/api/v1/captures/";
  const std::vector<Case> cases = {
      // Routes and methods.
      {"unknown path", req("GET", "/api/v2/status"), 404},
      {"absolute-form target", req("GET", "http://127.0.0.1/api/v1/status"), 404},
      {"empty capture name", req("GET", cap), 404},
      {"POST to status", req("POST", "/api/v1/status", "{}", token), 405},
      {"DELETE events", req("DELETE", "/api/v1/events"), 405},
      {"PUT metrics", req("PUT", "/metrics", "x"), 405},
      {"POST captures", req("POST", "/api/v1/captures", "{}", token), 405},
      {"PATCH a capture", req("PATCH", cap + kCapture, "{}", token), 405},
      {"POST capture ring", req("POST", "/api/v1/capture?seconds=1", "{}", token), 405},
      {"GET commands", req("GET", cmd), 405},
      {"unknown method", req("BREW", "/api/v1/status"), 405},
      // Queries.
      {"since not a number", req("GET", "/api/v1/events?since=-1"), 400},
      {"since overflow", req("GET", "/api/v1/events?since=99999999999999999999999"), 400},
      {"seconds missing", req("GET", "/api/v1/capture"), 400},
      {"seconds zero", req("GET", "/api/v1/capture?seconds=0"), 400},
      {"seconds over the ring", req("GET", "/api/v1/capture?seconds=1000"), 400},
      {"seconds nan", req("GET", "/api/v1/capture?seconds=nan"), 400},
      {"seconds trailing junk", req("GET", "/api/v1/capture?seconds=1s"), 400},
      // Path traversal on the captures.
      {"dot dot", req("GET", cap + ".."), 400},
      {"dot dot slash", req("GET", cap + "../state/web-token"), 400},
      {"doubled", req("GET", cap + "../../../../etc/passwd"), 400},
      {"encoded dots", req("GET", cap + "%2e%2e%2fstate%2fweb-token"), 400},
      {"encoded slash", req("GET", cap + "..%2Fstate%2Fweb-token"), 400},
      {"double encoded", req("GET", cap + "%252e%252e%252fweb-token"), 400},
      {"backslashes", req("GET", cap + "..\\..\\state\\web-token"), 400},
      {"absolute", req("GET", cap + "/etc/passwd"), 400},
      {"capture then up", req("GET", cap + kCapture + "/../../state/web-token"), 400},
      {"NUL", req("GET", cap + kCapture + "%00"), 400},
      {"not a capture in the folder", req("GET", cap + "events.jsonl"), 400},
      {"symlink out named as a capture", req("GET", cap + kSymlinkOut), 404},
      {"no such capture", req("GET", cap + "trip-20991213T073000.123Z-zone_d.csv"), 404},
      // Commands: token, JSON, vocabulary.
      {"no token", req("POST", cmd, R"({"command": "levitate"})"), 401},
      {"wrong token", req("POST", cmd, R"({"command": "levitate"})", token.substr(1) + "0"), 401},
      {"token as basic auth",
       req("POST", cmd, R"({"command": "levitate"})", "", "Authorization: Basic " + token + "\r\n"),
       401},
      {"malformed JSON", req("POST", cmd, R"({"command": )", token), 400},
      {"trailing garbage", req("POST", cmd, R"({"command": "land"} x)", token), 400},
      {"empty body", req("POST", cmd, "", token), 400},
      {"not an object", req("POST", cmd, R"(["levitate"])", token), 400},
      {"unknown command", req("POST", cmd, R"({"command": "fly"})", token), 400},
      {"unknown key", req("POST", cmd, R"({"command": "land", "speed": 3})", token), 400},
      {"wrong type", req("POST", cmd, R"({"command": "set_speed", "speed_hz": "fast"})", token),
       400},
      {"out of range", req("POST", cmd, R"({"command": "set_speed", "speed_hz": 1e9})", token),
       400},
      {"a time", req("POST", cmd, R"({"command": "levitate", "t_s": 5})", token), 400},
      {"a number beyond a double",
       req("POST", cmd, R"({"command": "set_speed", "speed_hz": 1e400})", token), 400},
      {"not UTF-8", req("POST", cmd, "{\"command\": \"land\", \"\xff\": 1}", token), 400},
      {"deep nesting", req("POST", cmd, std::string(5000, '[') + std::string(5000, ']'), token),
       400},
      // The transport's limits and malformed HTTP.
      {"body over 16 KiB",
       req("POST", cmd, R"({"command": "land", "pad": ")" + std::string(17000, 'a') + "\"}", token),
       413},
      {"header over 8 KiB",
       req("GET", "/api/v1/status", "", "", "X-Pad: " + std::string(9000, 'a') + "\r\n"), 431},
      {"not HTTP", "\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03 TLS hello?\r\n\r\n", 400},
      {"bad request line", "GET\r\n\r\n", 400},
      {"bad content length",
       "POST /api/v1/commands HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n", 400},
      {"bad chunk",
       "POST /api/v1/commands HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n",
       400},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const Reply r = raw(port, c.bytes);
    EXPECT_EQ(r.status, c.status) << r.body;
    if (r.status >= 400 && r.status != 409) {
      const auto j = nlohmann::json::parse(r.body, nullptr, false);
      EXPECT_TRUE(j.is_object() && j.contains("error")) << r.body;
    }
    EXPECT_EQ(r.body.find(token), std::string::npos) << r.body;
    expect_loop_runs(port);
    EXPECT_EQ(world_of(port, state_dir), before);
  }

  // Refused by the supervisor: 409, and the loop took it (counted), nothing else changed.
  const Reply refused = raw(port, req("POST", cmd, R"({"command": "land"})", token));
  EXPECT_EQ(refused.status, 409) << refused.body;
  EXPECT_EQ(refused.json()["reason"], "wrong_state");
  World after_409 = before;
  after_409.commands_taken = before.commands_taken.get<int>() + 1;
  expect_loop_runs(port);
  EXPECT_EQ(world_of(port, state_dir), after_409);

  // Half-sent requests (a header, a body cut short, a lone byte) and a crowd of them: another
  // client's request is answered meanwhile, promptly; each is dropped at the read timeout.
  std::vector<std::unique_ptr<net::io_context>> ios;
  std::vector<std::unique_ptr<tcp::socket>> slow;
  const std::vector<std::string> halves = {
      "GET /api/v1/status HTTP/1.1\r\nHost: x\r\n",
      "POST /api/v1/commands HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + token +
          "\r\nContent-Length: 100\r\n\r\n{\"command\": \"levi",
      "G"};
  for (int k = 0; k < 30; ++k) {
    ios.push_back(std::make_unique<net::io_context>());
    slow.push_back(std::make_unique<tcp::socket>(*ios.back()));
    slow.back()->connect(
        tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
    net::write(*slow.back(), net::buffer(halves[static_cast<std::size_t>(k) % halves.size()]));
  }
  const auto asked = std::chrono::steady_clock::now();
  const Reply meanwhile = status(port);
  EXPECT_EQ(meanwhile.status, 200);
  EXPECT_LT(std::chrono::steady_clock::now() - asked, 1500ms);  // not held: they wait 3 s
  for (auto& s : slow) {
    char byte = 0;
    beast::error_code ec;
    const std::size_t n = net::read(*s, net::buffer(&byte, 1), ec);  // until the server closes
    EXPECT_EQ(n, 0u);
    EXPECT_EQ(ec, net::error::eof);
  }
  expect_loop_runs(port);
  EXPECT_EQ(world_of(port, state_dir), after_409);

  // Five wrong tokens from one address (three above): 429 for it, even with the right token;
  // reads go on.
  for (int i = 0; i < 2; ++i) EXPECT_EQ(raw(port, req("POST", cmd, "{}", "nope")).status, 401);
  const Reply blocked = raw(port, req("POST", cmd, R"({"command": "levitate"})", token));
  EXPECT_EQ(blocked.status, 429) << blocked.body;
  EXPECT_EQ(status(port).status, 200);
  expect_loop_runs(port);
  EXPECT_EQ(world_of(port, state_dir), after_409);

  // Every write attempt was audited, and the daemon stops cleanly.
  int audited = 0;
  for (std::uint64_t since = 0, count = 1; count > 0;) {
    const nlohmann::json page =
        request(port, http::verb::get, "/api/v1/events?since=" + std::to_string(since)).json();
    for (const auto& e : page["events"]) audited += e["type"] == "web_command";
    since = page["next"];
    count = page["count"];
  }
  EXPECT_GE(audited, 20);
  EXPECT_EQ(d.stop(), 0) << d.output();
}

}  // namespace
