// The dashboard's static files (web/static_files.hpp): / and /assets/ from the asset root with
// their types and caching headers, and no path outside the root, ever: "..", "." and empty
// segments, their percent-encoded forms, backslashes and NULs, absolute paths, symlinks that
// lead out, hidden files, directories. Through Api::handle and over HTTP (the real server on
// an ephemeral port, the target sent as written).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "web/api.hpp"
#include "web/http_client.hpp"
#include "web/static_files.hpp"
#include "web/web_server.hpp"

namespace {

namespace fs = std::filesystem;
using ambd::web::ApiResponse;
using ambd::web::serve_static;
using ambd::web::static_target;

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// An asset root with index.html and one asset, beside a secret it must never serve, and
// symlinks: one inside (allowed), two leading out.
class StaticRoot : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() /
            ("ambd_static_" + std::to_string(getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(base_);
    root_ = base_ / "dist";
    write(root_ / "index.html", "<!doctype html><title>ambd</title>");
    write(root_ / "assets" / "app-ABC.js", "console.log(1)");
    write(root_ / "assets" / "app-ABC.css", "body{}");
    write(root_ / "assets" / ".hidden", "hidden");
    write(base_ / "secret.txt", "SECRET");
    write(base_ / "dist-other" / "x.js", "OTHER");  // a sibling whose name starts like the root
    fs::create_symlink(root_ / "assets" / "app-ABC.js", root_ / "assets" / "inside.js");
    fs::create_symlink(base_ / "secret.txt", root_ / "assets" / "out.txt");
    fs::create_directory_symlink(base_, root_ / "assets" / "up");
  }
  void TearDown() override { fs::remove_all(base_); }

  [[nodiscard]] ApiResponse get(const std::string& path) const {
    return serve_static(root_, "GET", path);
  }

  fs::path base_;
  fs::path root_;
};

std::string header(const ApiResponse& r, const std::string& name) {
  for (const auto& [k, v] : r.headers) {
    if (k == name) return v;
  }
  return "";
}

TEST_F(StaticRoot, ServesIndexAndAssetsWithTypesAndCaching) {
  const ApiResponse index = get("/");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(index.body, "<!doctype html><title>ambd</title>");
  EXPECT_EQ(index.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(header(index, "Cache-Control"), "no-cache");  // names this build's assets
  EXPECT_NE(header(index, "Content-Security-Policy").find("default-src 'self'"), std::string::npos);
  EXPECT_EQ(get("/index.html").body, index.body);

  const ApiResponse js = get("/assets/app-ABC.js");
  EXPECT_EQ(js.status, 200);
  EXPECT_EQ(js.body, "console.log(1)");
  EXPECT_EQ(js.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(header(js, "Cache-Control"), "public, max-age=31536000, immutable");
  EXPECT_EQ(header(js, "X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(get("/assets/app-ABC.css").content_type, "text/css; charset=utf-8");
  EXPECT_EQ(get("/assets/app%2DABC.js").body, "console.log(1)");  // encoded, still inside
  EXPECT_EQ(get("/assets/inside.js").body, "console.log(1)");     // a link within the root
}

TEST_F(StaticRoot, RefusesEveryPathOutOfTheRoot) {
  for (const char* path :
       {"/assets/../../secret.txt", "/assets/%2e%2e/%2e%2e/secret.txt", "/assets/%2E%2E/index.html",
        "/assets/.%2e/index.html", "/assets/./app-ABC.js", "/assets//etc/passwd",
        "/assets/%2Fetc%2Fpasswd", "/assets/..%5c..%5csecret.txt", "/assets/a%00.js", "/assets/%zz",
        "/assets/%2", "/assets/.hidden", "/assets/"}) {
    const ApiResponse r = get(path);
    EXPECT_EQ(r.status, 400) << path;
    EXPECT_EQ(r.body.find("SECRET"), std::string::npos) << path;
  }
  // Links leading out, folders, missing files, other prefixes: no such dashboard file.
  for (const char* path : {"/assets/out.txt", "/assets/up/secret.txt", "/assets/up/dist-other/x.js",
                           "/assets", "/assets/missing.js", "/secret.txt", "/../secret.txt",
                           "/etc/passwd", "//etc/passwd", "/dist/index.html"}) {
    const ApiResponse r = get(path);
    EXPECT_EQ(r.status, 404) << path;
    EXPECT_EQ(r.body.find("SECRET"), std::string::npos) << path;
    EXPECT_EQ(r.body.find("OTHER"), std::string::npos) << path;
  }
  // The asset root itself given through a link is fine; what it contains stays the rule.
  fs::create_directory_symlink(root_, base_ / "root-link");
  EXPECT_EQ(serve_static(base_ / "root-link", "GET", "/assets/app-ABC.js").status, 200);
  EXPECT_EQ(serve_static(base_ / "root-link", "GET", "/assets/out.txt").status, 404);
}

TEST_F(StaticRoot, OnlyGetAndAMissingRootSaysSo) {
  const ApiResponse post = serve_static(root_, "POST", "/");
  EXPECT_EQ(post.status, 405);
  EXPECT_EQ(header(post, "Allow"), "GET");
  const ApiResponse none = serve_static(base_ / "not-built", "GET", "/");
  EXPECT_EQ(none.status, 404);
  EXPECT_NE(none.body.find("not installed"), std::string::npos) << none.body;
}

TEST(StaticTarget, MapsOnlyTheIndexAndAssets) {
  EXPECT_EQ(static_target("/").relative, "index.html");
  EXPECT_EQ(static_target("/assets/a/b.js").relative, "assets/a/b.js");
  EXPECT_TRUE(static_target("/assets/a.js").immutable);
  EXPECT_FALSE(static_target("/").immutable);
  EXPECT_EQ(static_target("/favicon.ico").status, 404);
  EXPECT_EQ(static_target("/assets/a/../b.js").status, 400);
  EXPECT_EQ(ambd::web::content_type_for("x.svg"), "image/svg+xml");
  EXPECT_EQ(ambd::web::content_type_for("x.bin"), "application/octet-stream");
}

// Over HTTP: the API routes its own paths, the rest goes to the asset root; the server does
// not normalise a target before the rules see it.
TEST_F(StaticRoot, OverHttpTheSameRules) {
  ambd::web::CommandInbox inbox;
  ambd::web::StatusBoard board(1000.0);
  ambd::web::Api api(ambd::web::ApiContext{.inbox = inbox,
                                           .status = board,
                                           .event_log = base_ / "events.jsonl",
                                           .axis_names = {"x", "y"},
                                           .token = "0123456789abcdef0123",
                                           .command_timeout = std::chrono::milliseconds(100),
                                           .ui_dir = root_});
  ambd::web::WebServer server("127.0.0.1", 0, ambd::web::ServerLimits{}, api);
  server.start();
  auto get_http = [&](const std::string& target) {
    return ambd::web::http_request("127.0.0.1", server.port(), "GET", target, "", "", 5.0);
  };
  EXPECT_EQ(get_http("/").status, 200);
  EXPECT_EQ(get_http("/").body, "<!doctype html><title>ambd</title>");
  EXPECT_EQ(get_http("/assets/app-ABC.js?v=1").body, "console.log(1)");
  for (const char* target : {"/assets/../../secret.txt", "/assets/%2e%2e/%2e%2e/secret.txt",
                             "/assets//etc/passwd", "/assets/..%2f..%2fsecret.txt"}) {
    const auto a = get_http(target);
    EXPECT_EQ(a.status, 400) << target;
    EXPECT_EQ(a.body.find("SECRET"), std::string::npos) << target;
  }
  EXPECT_EQ(get_http("/assets/out.txt").status, 404);
  EXPECT_EQ(get_http("/../secret.txt").status, 404);
  EXPECT_EQ(get_http("/api/v1/nothing").status, 404);  // API paths never reach the files
  const auto supervisor = get_http("/api/v1/supervisor");
  EXPECT_EQ(supervisor.status, 200);
  const auto j = nlohmann::json::parse(supervisor.body);
  EXPECT_EQ(j.at("states").at(0), "idle");
  EXPECT_EQ(j.at("transitions").at(1).at("event"), "levitate");  // after rig_deactivated
  EXPECT_EQ(j.at("transitions").at(1).at("to"), "levitating");
  server.stop();
}

}  // namespace
