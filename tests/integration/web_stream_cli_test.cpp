// GET /api/v1/stream against the real daemon (`ambd run` on the sim rig, an ephemeral port) with
// a real WebSocket client (tests/ws_client.hpp): every message type with sane content (at 60 Hz
// the displacement spectrum peaks at 60 Hz and 1x leads the harmonics; the plant's force and
// the design estimate agree), the Origin rule (403), the token rule (401; header and query
// parameter), an oversize client message (closed 1009), a stalled client that never reads
// (dropped; the daemon's memory does not grow; another client is not delayed), TLS with a
// certificate made at test time; after each bad input the loop still runs.
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "tests/ws_client.hpp"
#include "web/http_client.hpp"
#include "web_daemon.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using ambd::test::WsClient;
using ambd::test::WsOptions;
using nlohmann::json;

using StreamDaemon = ambd::test::web::Daemon;

std::string write_config(const fs::path& dir, const json& web, const json& plant_overrides = {}) {
  json cfg = ambd::test::read_shipped_json("config/ambd.json");
  cfg["web"] = web;
  if (!plant_overrides.is_null()) cfg["plant"]["overrides"] = plant_overrides;
  const fs::path p = dir / "ambd.json";
  ambd::test::write_json_file(p, cfg);
  return p.string();
}

json get(int port, const std::string& target, const std::string& token = "") {
  const auto r = ambd::web::http_request("127.0.0.1", port, "GET", target, "", token, 5.0);
  return r.status == 200 && target != "/metrics" ? json::parse(r.body) : json{{"status", r.status}};
}

int post(int port, const std::string& body, const std::string& token) {
  return ambd::web::http_request("127.0.0.1", port, "POST", "/api/v1/commands", body, token, 5.0)
      .status;
}

void expect_loop_runs(int port, const std::string& token = "") {
  const auto a = get(port, "/api/v1/status", token)["loop"]["periods"].get<std::uint64_t>();
  std::this_thread::sleep_for(60ms);
  const json b = get(port, "/api/v1/status", token);
  EXPECT_GT(b["loop"]["periods"].get<std::uint64_t>(), a);
  EXPECT_TRUE(b["loop"]["running"].get<bool>());
}

bool wait_for_state(int port, const std::string& want, const std::string& token = "") {
  for (int i = 0; i < 200; ++i) {
    if (get(port, "/api/v1/status", token).value("state", "") == want) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

WsOptions opts(const std::string& target, const std::string& origin,
               const std::string& authorization, const std::string& ca_file) {
  WsOptions o;
  if (!target.empty()) o.target = target;
  o.origin = origin;
  o.authorization = authorization;
  o.ca_file = ca_file;
  return o;
}

int open_stream(WsClient& c, int port, WsOptions o = {}) {
  return c.connect(port, o);
}

// The frequency of the largest bin at or above from_hz.
double peak_hz(const json& spectrum, const std::string& axis, double from_hz) {
  const double df = spectrum["df_hz"].get<double>();
  const json& bins = spectrum["axes"][axis];
  double best = -1.0;
  std::size_t at = 0;
  for (std::size_t k = static_cast<std::size_t>(std::ceil(from_hz / df)); k < bins.size(); ++k) {
    if (bins[k].is_number() && bins[k].get<double>() > best) {
      best = bins[k].get<double>();
      at = k;
    }
  }
  return static_cast<double>(at) * df;
}

TEST(WebStreamCli, EveryMessageTypeWithSaneContent) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_stream_cli", "messages");
  // Ten times paper A's unbalance, so that 1x leads the sensor runout's 3x and 5x lines in
  // every signal (the PID passes those to the current and the force).
  StreamDaemon d(dir, write_config(dir, json::object(), {{"eccentricity_m", 13.3e-6}}),
                 "--levitate");
  const int port = d.port();
  ASSERT_GT(port, 0) << d.output();
  ASSERT_TRUE(wait_for_state(port, "levitated")) << d.output();
  WsClient c;
  ASSERT_EQ(open_stream(c, port), 101);
  // After the client is there: a command (its audit line and the loop's reply are events).
  ASSERT_EQ(post(port, R"({"command": "set_speed", "speed_hz": 60})", d.token()), 202);

  std::map<std::string, json> seen;  // "spectrum/<signal>/<source>", "harmonics", ...
  double at_speed_since_s = -1.0;    // loop time from which the harmonics saw 60 Hz
  const auto until = std::chrono::steady_clock::now() + 25s;
  while (std::chrono::steady_clock::now() < until) {
    const auto text = c.read(2.0);
    ASSERT_TRUE(text) << c.last_error();
    const json m = json::parse(*text);
    ASSERT_TRUE(m.contains("type"));
    ASSERT_EQ(text->rfind("{\"type\":", 0), 0u) << "type first: " << text->substr(0, 40);
    const std::string type = m["type"];
    if (type == "harmonics" && std::abs(m["speed_hz"].get<double>() - 60.0) < 0.2 &&
        at_speed_since_s < 0.0) {
      at_speed_since_s = m["t_s"].get<double>();
    }
    // Content is judged at speed only: a window wholly after the speed was reached.
    const bool settled = at_speed_since_s >= 0.0 && m.contains("t_s") &&
                         m["t_s"].get<double>() > at_speed_since_s + 1.0;
    std::string key = type;
    if (type == "spectrum") {
      key += "/" + m["signal"].get<std::string>() + "/" + m.value("force_source", "");
    }
    if (type == "state" || type == "event" || type == "trace" || settled) seen[key] = m;
    if (seen.size() == 9) break;
  }
  ASSERT_EQ(seen.size(), 9u) << [&] {
    std::string keys;
    for (const auto& [k, v] : seen) keys += k + " ";
    return keys;
  }();

  EXPECT_EQ(seen["state"]["status"]["state"], "levitated");
  EXPECT_TRUE(seen["state"]["status"]["loop"]["running"].get<bool>());
  EXPECT_TRUE(seen["event"]["event"].is_object());
  EXPECT_GT(seen["event"]["line"].get<int>(), 0);

  // Spectra: 0 to the decimated band's Nyquist frequency (5 kHz -> 2.5 kHz, 2048 samples).
  const json& disp = seen["spectrum/displacement/"];
  EXPECT_EQ(disp["unit"], "m");
  EXPECT_NEAR(disp["df_hz"].get<double>(), 5000.0 / 2048.0, 1e-3);
  ASSERT_EQ(disp["axes"]["x"].size(), 1025u);
  ASSERT_EQ(disp["axes"]["y"].size(), 1025u);
  const double df = disp["df_hz"].get<double>();
  // The unbalance: the displacement's largest line above 20 Hz is the rotation frequency.
  EXPECT_NEAR(peak_hz(disp, "x", 20.0), 60.0, 1.5 * df);
  EXPECT_NEAR(peak_hz(disp, "y", 20.0), 60.0, 1.5 * df);
  EXPECT_EQ(seen["spectrum/current/"]["unit"], "A");
  EXPECT_NEAR(peak_hz(seen["spectrum/current/"], "x", 20.0), 60.0, 1.5 * df);
  EXPECT_EQ(seen["spectrum/force/plant"]["unit"], "N");
  EXPECT_NEAR(peak_hz(seen["spectrum/force/plant"], "x", 20.0), 60.0, 1.5 * df);
  EXPECT_NEAR(peak_hz(seen["spectrum/force/estimate"], "x", 20.0), 60.0, 1.5 * df);

  // Harmonics: at the speed; 1x leads displacement; the estimate k_x x + k_i i of the design
  // plant (the sim plant is the design plant here) agrees with the plant's own force.
  const json& h = seen["harmonics"];
  EXPECT_NEAR(h["speed_hz"].get<double>(), 60.0, 0.2);
  EXPECT_EQ(h["orders"], json::array({1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(h["force_source"], "plant");
  for (const std::string axis : {"x", "y"}) {
    const json& dx = h["signals"]["displacement"][axis];
    ASSERT_EQ(dx.size(), 7u);
    ASSERT_TRUE(dx[0].is_number()) << h.dump();
    for (std::size_t k = 1; k < 7; ++k) {
      if (dx[k].is_number()) {
        EXPECT_GT(dx[0].get<double>(), dx[k].get<double>() + 6.0) << k + 1;
      }
    }
    // 13.3 um eccentricity under PID: a micrometre-level 1x (-120 dB re 1 m is 1 um).
    EXPECT_GT(dx[0].get<double>(), -130.0);
    EXPECT_LT(dx[0].get<double>(), -80.0);
    // The spectrum's 60 Hz line reads the same level (Hann scalloping: at most 1.42 dB).
    const double line_m = disp["axes"][axis][static_cast<std::size_t>(std::lround(60.0 / df))];
    EXPECT_NEAR(20.0 * std::log10(line_m), dx[0].get<double>(), 2.0) << axis;
    const double plant_db = h["signals"]["force"][axis][0].get<double>();
    const double estimate_db = h["signals"]["force_estimate"][axis][0].get<double>();
    EXPECT_NEAR(plant_db, estimate_db, 3.0) << axis;
    EXPECT_TRUE(h["signals"]["current"][axis][0].is_number());
  }

  // Orbit: one plane, x and y, within the clearance (250 um).
  const json& plane = seen["orbit"]["planes"][0];
  EXPECT_EQ(plane["x_axis"], "x");
  EXPECT_EQ(plane["y_axis"], "y");
  ASSERT_EQ(plane["x_m"].size(), 500u);
  ASSERT_EQ(plane["y_m"].size(), 500u);
  for (const auto& v : plane["x_m"]) EXPECT_LT(std::abs(v.get<double>()), 250e-6);

  // Trace: contiguous samples at the decimated rate.
  const json& t = seen["trace"];
  EXPECT_NEAR(t["dt_s"].get<double>(), 2e-4, 1e-9);
  const auto n = t["samples"].get<std::size_t>();
  EXPECT_GT(n, 0u);
  EXPECT_EQ(t["signals"]["displacement_m"]["x"].size(), n);
  EXPECT_EQ(t["signals"]["current_A"]["y"].size(), n);
  EXPECT_EQ(t["signals"]["force_N"]["x"].size(), n);

  // The stream clients count as open connections in /metrics.
  const auto metrics = ambd::web::http_request("127.0.0.1", port, "GET", "/metrics", "", "", 5.0);
  EXPECT_NE(metrics.body.find("ambd_web_stream_clients 1"), std::string::npos) << metrics.body;
  expect_loop_runs(port);
}

TEST(WebStreamCli, OriginRuleAnd426) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_stream_cli", "origin");
  StreamDaemon d(dir, write_config(dir, {{"allowed_origins", {"http://dashboard.lab:9000"}}}));
  const int port = d.port();
  ASSERT_GT(port, 0) << d.output();
  WsClient evil;
  EXPECT_EQ(open_stream(evil, port, opts("", "http://evil.example", "", "")), 403);
  EXPECT_NE(evil.refusal_body().find("Origin"), std::string::npos) << evil.refusal_body();
  WsClient other_port;  // the same host on another port is another origin
  EXPECT_EQ(open_stream(other_port, port, opts("", "http://127.0.0.1:1", "", "")), 403);
  WsClient own;
  EXPECT_EQ(open_stream(own, port, opts("", "http://127.0.0.1:" + std::to_string(port), "", "")),
            101);
  WsClient listed;
  EXPECT_EQ(open_stream(listed, port, opts("", "http://dashboard.lab:9000", "", "")), 101);
  EXPECT_TRUE(listed.read(2.0)) << listed.last_error();
  // A plain GET of the stream's path: 426, Upgrade: websocket.
  EXPECT_EQ(ambd::web::http_request("127.0.0.1", port, "GET", "/api/v1/stream", "", "", 5.0).status,
            426);
  expect_loop_runs(port);
}

TEST(WebStreamCli, TokenRuleWhenReadsAreNotPublic) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_stream_cli", "token");
  StreamDaemon d(dir, write_config(dir, {{"public_read", false}}));
  const int port = d.port();
  ASSERT_GT(port, 0) << d.output();
  const std::string token = d.token();
  WsClient none;
  EXPECT_EQ(open_stream(none, port), 401);
  WsClient wrong;
  EXPECT_EQ(open_stream(wrong, port, opts("", "", "Bearer " + token + "x", "")), 401);
  WsClient wrong_query;
  EXPECT_EQ(open_stream(wrong_query, port, opts("/api/v1/stream?token=nope", "", "", "")), 401);
  WsClient header;
  EXPECT_EQ(open_stream(header, port, opts("", "", "Bearer " + token, "")), 101);
  EXPECT_TRUE(header.read(2.0)) << header.last_error();
  WsClient query;  // a browser's way: it cannot set headers on a WebSocket
  EXPECT_EQ(open_stream(query, port, opts("/api/v1/stream?token=" + token, "", "", "")), 101);
  EXPECT_TRUE(query.read(2.0)) << query.last_error();
  expect_loop_runs(port, token);
}

TEST(WebStreamCli, OversizeClientMessageClosesOnlyThatClient) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_stream_cli", "oversize");
  StreamDaemon d(dir, write_config(dir, json::object()));
  const int port = d.port();
  ASSERT_GT(port, 0) << d.output();
  WsClient big;
  WsClient bystander;
  ASSERT_EQ(open_stream(big, port), 101);
  ASSERT_EQ(open_stream(bystander, port), 101);
  ASSERT_TRUE(big.write(std::string(4096, 'a')));  // at the limit: taken and ignored
  ASSERT_TRUE(big.read(2.0)) << big.last_error();
  ASSERT_TRUE(big.write(std::string(5000, 'a')));
  // The server closes with 1009 (message too big); drain what was in flight before.
  for (int i = 0; i < 200 && big.read(2.0); ++i) {
  }
  EXPECT_EQ(big.close_code(), 1009) << big.last_error();
  EXPECT_TRUE(bystander.read(2.0)) << bystander.last_error();
  expect_loop_runs(port);
}

// A client that completes the handshake, then never reads: its socket's buffers fill, its
// frames are skipped, and at the write timeout it is dropped. Meanwhile another client gets
// its frames on time and the daemon's memory does not grow.
TEST(WebStreamCli, StalledClientIsDroppedWithoutGrowingMemoryOrDelayingOthers) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_stream_cli", "stalled");
  StreamDaemon d(dir, write_config(dir, json::object()), "--levitate");
  const int port = d.port();
  ASSERT_GT(port, 0) << d.output();
  ASSERT_TRUE(wait_for_state(port, "levitated")) << d.output();

  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  const int small = 4096;  // a small receive window: the server's writes block soon
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string upgrade =
      "GET /api/v1/stream HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
      "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
      "Sec-WebSocket-Version: 13\r\n\r\n";
  ASSERT_EQ(write(fd, upgrade.data(), upgrade.size()), static_cast<ssize_t>(upgrade.size()));
  char head[12] = {};
  ASSERT_EQ(recv(fd, head, sizeof head, MSG_WAITALL), 12);
  ASSERT_EQ(std::string(head, 12), "HTTP/1.1 101");
  // ... and from now on it reads nothing.

  WsClient live;
  ASSERT_EQ(open_stream(live, port), 101);
  auto sessions = [&] {
    const auto m = ambd::web::http_request("127.0.0.1", port, "GET", "/metrics", "", "", 5.0);
    const auto at = m.body.find("\nambd_web_stream_clients ");
    return at == std::string::npos ? -1 : std::atoi(m.body.c_str() + at + 25);
  };
  EXPECT_EQ(sessions(), 2);
  const long rss_start_kb = d.rss_kb();
  double worst_gap_s = 0.0;
  int harmonics = 0;
  auto last = std::chrono::steady_clock::now();
  const auto until = last + 16s;  // past the 10 s write timeout
  bool dropped = false;
  while (std::chrono::steady_clock::now() < until) {
    const auto text = live.read(2.0);
    ASSERT_TRUE(text) << live.last_error();
    if (text->rfind("{\"type\":\"harmonics\"", 0) != 0) continue;
    const auto now = std::chrono::steady_clock::now();
    worst_gap_s = std::max(worst_gap_s, std::chrono::duration<double>(now - last).count());
    last = now;
    ++harmonics;
    if (harmonics % 10 == 0 && sessions() == 1) dropped = true;
  }
  const long rss_end_kb = d.rss_kb();
  EXPECT_TRUE(dropped) << "the stalled client is still connected";
  EXPECT_GT(harmonics, 16 * 8);  // 10 Hz, give or take a loaded machine
  EXPECT_LT(worst_gap_s, 0.5);   // never held up by the stalled one
  EXPECT_LT(rss_end_kb - rss_start_kb, 4 * 1024) << rss_start_kb << " -> " << rss_end_kb;
  close(fd);
  expect_loop_runs(port);
}

// TLS: a self-signed certificate made now; the stream and the HTTP API both over it, verified
// against the certificate; a plain-HTTP request to the TLS port gets no answer.
TEST(WebStreamCli, TlsForTheStreamAndTheApi) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_stream_cli", "tls");
  const fs::path cert = dir / "cert.pem";
  const fs::path key = dir / "key.pem";
  const auto made = ambd::test::run_command(
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 -addext "
      "subjectAltName=IP:127.0.0.1 -keyout " +
      key.string() + " -out " + cert.string());
  ASSERT_EQ(made.exit_code, 0) << made.output;
  StreamDaemon d(
      dir, write_config(dir, {{"tls", {{"cert_file", cert.string()}, {"key_file", key.string()}}}}),
      "", "https");
  const int port = d.port();
  ASSERT_GT(port, 0) << d.output();
  WsClient c;
  ASSERT_EQ(open_stream(c, port, opts("", "", "", cert.string())), 101);
  const auto first = c.read(2.0);
  ASSERT_TRUE(first) << c.last_error();
  EXPECT_EQ(first->rfind("{\"type\":", 0), 0u);
  // The HTTP API over the same TLS port (the client's handshake to a non-stream path gets
  // the API's ordinary answer, 200 and the status).
  WsClient https;
  EXPECT_EQ(open_stream(https, port, opts("/api/v1/status", "", "", cert.string())), 200);
  EXPECT_EQ(json::parse(https.refusal_body())["loop"]["running"], true);
  // Plain HTTP to the TLS port: no HTTP answer.
  EXPECT_EQ(ambd::web::http_request("127.0.0.1", port, "GET", "/api/v1/status", "", "", 2.0).status,
            0);
  WsClient again;
  EXPECT_EQ(open_stream(again, port, opts("", "", "", cert.string())), 101);
  // A key that is not a key stops the start, naming the file.
  const fs::path bad = dir / "bad";
  fs::create_directories(bad);
  const auto r = ambd::test::run_ambd(
      "run --config " +
      write_config(bad, {{"tls", {{"cert_file", cert.string()}, {"key_file", cert.string()}}}}) +
      " --duration-s 1 --web-port 0 --log-dir " + (bad / "log").string() + " --state-dir " +
      (bad / "state").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("web.tls.key_file"), std::string::npos) << r.output;
}

}  // namespace
