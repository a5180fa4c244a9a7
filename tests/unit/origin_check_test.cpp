// The stream's Origin rule: the server's own origin or the allowlist; no Origin (not a browser)
// passes to the token rule.
#include "web/origin_check.hpp"

#include <gtest/gtest.h>

namespace {

using ambd::web::origin_allowed;

TEST(OriginCheck, OwnOriginAllowlistAndNothingElse) {
  const std::vector<std::string> none;
  const std::vector<std::string> list{"https://dashboard.lab:9000"};
  EXPECT_TRUE(origin_allowed("http://127.0.0.1:8080", "127.0.0.1:8080", false, none));
  EXPECT_TRUE(origin_allowed("HTTP://Rig-PC:8080", "rig-pc:8080", false, none));
  EXPECT_TRUE(origin_allowed("https://rig-pc:8443", "rig-pc:8443", true, none));
  EXPECT_FALSE(origin_allowed("http://rig-pc:8443", "rig-pc:8443", true, none));  // scheme
  EXPECT_FALSE(origin_allowed("http://127.0.0.1:8081", "127.0.0.1:8080", false, none));
  EXPECT_FALSE(origin_allowed("http://evil.example", "127.0.0.1:8080", false, none));
  EXPECT_FALSE(origin_allowed("null", "127.0.0.1:8080", false, none));
  EXPECT_FALSE(origin_allowed("http://127.0.0.1:8080", "", false, none));
  EXPECT_TRUE(origin_allowed("https://dashboard.lab:9000", "127.0.0.1:8080", false, list));
  EXPECT_FALSE(origin_allowed("https://dashboard.lab", "127.0.0.1:8080", false, list));
  EXPECT_TRUE(origin_allowed("", "127.0.0.1:8080", false, none));
}

}  // namespace
