// The captures over the API, through Api::handle as the server calls it: the list (only
// regular files named as trip captures; a symlink or a folder is not one), one file by a name
// the list has (400 for anything shaped like a path, 404 for a name it does not have), and
// the ring's newest seconds through the capture inbox, served by the "main thread" (here, the
// test), bounded by what the ring holds.
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "daemon/config/json_reader.hpp"
#include "web/api.hpp"
#include "web/capture_inbox.hpp"
#include "web/captures_api.hpp"

namespace {

namespace fs = std::filesystem;
using ambd::daemon::TelemetryRecord;
using ambd::web::Api;
using ambd::web::ApiRequest;
using ambd::web::ApiResponse;

constexpr const char* kName = "trip-20261213T073000.123Z-zone_d.csv";

struct Rig {
  fs::path dir = fs::temp_directory_path() / ("ambd_captures_api_" + std::to_string(getpid()));
  ambd::web::CommandInbox commands;
  ambd::web::StatusBoard board{10000.0};
  ambd::web::CaptureInbox ring{2};
  std::unique_ptr<Api> api;

  Rig() {
    fs::remove_all(dir);
    fs::create_directories(dir / "log");
    std::ofstream(dir / "log" / kName) << "t_s,seq\n1,2\n";
    std::ofstream(dir / "secret.csv") << "outside\n";
    fs::create_symlink(dir / "secret.csv", dir / "log" / "trip-20261213T073001.000Z-zone_d.csv");
    fs::create_directories(dir / "log" / "trip-20261213T073002.000Z-zone_d.csv");
    std::ofstream(dir / "log" / "notes.txt") << "not a capture\n";
    api = std::make_unique<Api>(
        ambd::web::ApiContext{commands,
                              board,
                              dir / "log" / "events.jsonl",
                              {"x", "y"},
                              "0123456789abcdef0123",
                              true,
                              std::chrono::milliseconds(100),
                              [](std::string_view) -> ambd::supervisor::OperatorCommand {
                                throw ambd::config::ConfigError("no commands here");
                              },
                              {},
                              {},
                              ambd::web::CaptureSource{dir / "log", &ring, 2.0},
                              {}});
  }
  ~Rig() { fs::remove_all(dir); }

  std::optional<ApiResponse> get(const std::string& target) {
    std::optional<ApiResponse> got;
    api->handle(ApiRequest{"GET", target, "", "", "127.0.0.1"},
                [&](ApiResponse r) { got = std::move(r); });
    return got;
  }
};

TEST(CapturesApi, ListsOnlyRegularFilesNamedAsCaptures) {
  Rig rig;
  const auto r = rig.get("/api/v1/captures");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  const auto j = nlohmann::json::parse(r->body);
  ASSERT_EQ(j["count"], 1) << r->body;
  EXPECT_EQ(j["captures"][0]["name"], kName);
  EXPECT_EQ(j["captures"][0]["size_bytes"], 12);
  EXPECT_EQ(j["captures"][0]["time"], "2026-12-13T07:30:00.123Z");
  EXPECT_EQ(j["captures"][0]["reason"], "zone_d");
}

TEST(CapturesApi, GivesAListedFileAndNothingOutsideTheFolder) {
  Rig rig;
  const auto ok = rig.get(std::string("/api/v1/captures/") + kName);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(ok->body, "t_s,seq\n1,2\n");
  EXPECT_EQ(ok->content_type.rfind("text/csv", 0), 0u);
  for (const char* bad :
       {"..", "../secret.csv", "..%2fsecret.csv", "%2e%2e%2fsecret.csv", "notes.txt",
        "trip-20261213T073000.123Z-zone_d.csv/..", "trip-x.csv", "/etc/passwd",
        "trip-20261213T073000.123Z-../../x.csv", "trip-20261213T073000.123Z-zone_d.csv%00"}) {
    const auto r = rig.get(std::string("/api/v1/captures/") + bad);
    ASSERT_TRUE(r) << bad;
    EXPECT_EQ(r->status, 400) << bad << ": " << r->body;
    EXPECT_EQ(r->body.find("outside"), std::string::npos);
  }
  // Shaped as a capture, but a symlink out, a folder, or not there: 404.
  for (const char* missing :
       {"trip-20261213T073001.000Z-zone_d.csv", "trip-20261213T073002.000Z-zone_d.csv",
        "trip-20991213T073000.123Z-zone_d.csv"}) {
    const auto r = rig.get(std::string("/api/v1/captures/") + missing);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 404) << missing << ": " << r->body;
  }
  EXPECT_EQ(rig.get("/api/v1/captures/")->status, 404);
}

TEST(CapturesApi, TheRingsNewestSecondsComeFromTheMainThreadsServe) {
  Rig rig;
  std::optional<ApiResponse> got;
  rig.api->handle(ApiRequest{"GET", "/api/v1/capture?seconds=0.5", "", "", "c"},
                  [&](ApiResponse r) { got = std::move(r); });
  EXPECT_FALSE(got);  // waits for the main thread
  std::vector<double> asked;
  rig.ring.serve([&](double s) {
    asked.push_back(s);
    std::vector<TelemetryRecord> records(3);
    for (std::size_t i = 0; i < records.size(); ++i) {
      records[i].seq = i;
      records[i].t_s = 0.0001 * static_cast<double>(i);
    }
    return records;
  });
  ASSERT_EQ(asked, std::vector<double>{0.5});
  ASSERT_TRUE(got);
  EXPECT_EQ(got->status, 200);
  EXPECT_EQ(got->body.rfind("t_s,seq,x,y,i_ref_x,", 0), 0u) << got->body;
  EXPECT_EQ(std::count(got->body.begin(), got->body.end(), '\n'), 4);

  for (const char* bad : {"", "?seconds=", "?seconds=0", "?seconds=-1", "?seconds=2.5",
                          "?seconds=nan", "?seconds=inf", "?seconds=1x", "?s=1"}) {
    const auto r = rig.get(std::string("/api/v1/capture") + bad);
    ASSERT_TRUE(r) << bad;
    EXPECT_EQ(r->status, 400) << bad;
    EXPECT_NE(r->body.find("(0, 2]"), std::string::npos) << r->body;
  }
  // A flood is refused, not queued; stopping answers what waits.
  int answered_503 = 0;
  for (int i = 0; i < 3; ++i) {
    rig.api->handle(ApiRequest{"GET", "/api/v1/capture?seconds=1", "", "", "c"},
                    [&](ApiResponse r) { answered_503 += r.status == 503; });
  }
  EXPECT_EQ(answered_503, 1);
  rig.ring.close();
  EXPECT_EQ(answered_503, 3);
}

}  // namespace
