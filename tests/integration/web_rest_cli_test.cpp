// The captures and the event follower against the real daemon on the sim rig: a sensor fault
// injected while levitated trips it; the trip's CSV is listed by GET /api/v1/captures (name,
// size, time, reason as on disk) and served byte for byte by GET /api/v1/captures/{name} and
// `ambd ctl captures NAME`; GET /api/v1/capture?seconds=S gives the ring's newest S s at the
// loop's rate; `ambd ctl events --follow` prints each event as a JSON line as it comes, ends
// on Ctrl-C with 0, and with 4 when there is no daemon.
#include <signal.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "web_daemon.hpp"

namespace {

using namespace ambd::test::web;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) out.push_back(line);
  return out;
}

// The shipped config with a garbage x sensor from t_s on the plant's clock: a trip.
std::string config_with_trip(const fs::path& dir, double t_s) {
  nlohmann::json cfg = ambd::test::read_shipped_json("config/ambd.json");
  cfg["fault_injection"] = {
      {"enabled", true},
      {"faults",
       {{{"t_s", t_s}, {"component", "displacement_sensor"}, {"axis", "x"}, {"kind", "garbage"}}}}};
  const fs::path p = dir / "ambd.json";
  ambd::test::write_json_file(p, cfg);
  return p.string();
}

template <typename Pred>
bool within_s(double seconds, Pred done) {
  for (int i = 0; i < static_cast<int>(seconds * 20.0); ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(50ms);
  }
  return done();
}

TEST(WebRestCli, TripCapturesAreListedAndServedAndCtlFollowsTheEvents) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_web_rest", "trip");
  Daemon d(dir, config_with_trip(dir, 2.5));
  const int port = d.port();
  ASSERT_GT(port, 0) << d.output();
  const std::string ctl = std::string(AMBD_BINARY) + " ctl --port " + std::to_string(port) + " ";
  Process follow(ctl + "events --follow", dir / "follow.txt");

  EXPECT_EQ(request(port, http::verb::get, "/api/v1/captures").json()["count"], 0);
  ASSERT_EQ(command(port, R"({"command": "levitate"})", d.token()).status, 202);
  ASSERT_TRUE(within_s(10.0, [&] { return state_of(port) == "faulted"; })) << d.output();

  // The ring's newest half second: the periods in it (a loaded machine skips some), in
  // order, the capture's columns.
  const Reply ring = request(port, http::verb::get, "/api/v1/capture?seconds=0.5");
  ASSERT_EQ(ring.status, 200) << ring.body;
  const auto ring_lines = lines_of(ring.body);
  ASSERT_GE(ring_lines.size(), 2500u);  // 5000 periods at 10 kHz
  EXPECT_LE(ring_lines.size(), 5002u);
  double first_t = 0, last_t = 0, t = 0;
  unsigned long long seq = 0, previous_seq = 0;
  for (std::size_t k = 1; k < ring_lines.size(); ++k) {
    ASSERT_EQ(std::sscanf(ring_lines[k].c_str(), "%lf,%llu", &t, &seq), 2) << ring_lines[k];
    if (k == 1) first_t = t;
    if (k > 1) {
      EXPECT_GT(seq, previous_seq);
    }
    previous_seq = seq;
    last_t = t;
  }
  EXPECT_LE(last_t - first_t, 0.5);
  EXPECT_GE(last_t - first_t, 0.45);

  // The trip's capture, once its writer is done: listed as on disk, served byte for byte.
  nlohmann::json list;
  ASSERT_TRUE(within_s(5.0, [&] {
    list = request(port, http::verb::get, "/api/v1/captures").json();
    return list["count"] == 1;
  })) << list.dump();
  const auto& c = list["captures"][0];
  const std::string name = c["name"];
  const fs::path file = dir / "log" / name;
  ASSERT_TRUE(fs::is_regular_file(file)) << name;
  EXPECT_EQ(c["size_bytes"].get<std::uintmax_t>(), fs::file_size(file));
  const std::string reason = c["reason"];
  EXPECT_EQ(name.substr(name.size() - 4 - reason.size()), reason + ".csv");
  EXPECT_EQ(c["time"].get<std::string>().size(), 24u);  // 2026-12-13T07:30:00.123Z
  const std::string content = file_text(file);
  const Reply got = request(port, http::verb::get, "/api/v1/captures/" + name);
  ASSERT_EQ(got.status, 200);
  EXPECT_EQ(got.body, content);
  EXPECT_EQ(lines_of(content)[0], ring_lines[0]);  // one header for both
  const auto by_ctl =
      ambd::test::run_ambd("ctl --port " + std::to_string(port) + " captures " + name);
  EXPECT_EQ(by_ctl.exit_code, 0);
  EXPECT_EQ(by_ctl.output, content);
  const auto listed = ambd::test::run_ambd("ctl --port " + std::to_string(port) + " captures");
  EXPECT_EQ(listed.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(listed.output), list);
  EXPECT_EQ(ambd::test::run_ambd("ctl --port " + std::to_string(port) +
                                 " captures trip-20991213T073000.123Z-zone_d.csv")
                .exit_code,
            2);  // 404
  EXPECT_EQ(ambd::test::run_ambd("ctl --port " + std::to_string(port) + " capture 1e9").exit_code,
            2);  // 400

  // The follower saw it all as JSON lines, in order; Ctrl-C ends it with 0.
  ASSERT_TRUE(within_s(5.0, [&] {
    return follow.output().find("\"type\":\"trip_capture\"") != std::string::npos;
  })) << follow.output();
  EXPECT_EQ(follow.stop(SIGINT), 0) << follow.output();
  std::vector<std::string> types;
  for (const std::string& line : lines_of(follow.output())) {
    types.push_back(nlohmann::json::parse(line)["type"].get<std::string>());
  }
  const auto at = [&](const std::string& type) {
    return std::find(types.begin(), types.end(), type) - types.begin();
  };
  EXPECT_EQ(types.front(), "daemon_start");
  EXPECT_LT(at("web_command"), at("command_reply"));
  EXPECT_LT(at("command_reply"), at("trip_capture"));
  EXPECT_LT(at("trip_capture"), static_cast<long>(types.size()));

  EXPECT_EQ(d.stop(), 0) << d.output();
  Process gone(ctl + "events --follow", dir / "gone.txt");
  EXPECT_EQ(gone.wait(), 4) << gone.output();
}

}  // namespace
