#include "daemon/config/json_reader.hpp"

#include <gtest/gtest.h>

namespace ambd::config {
namespace {

std::string error_of(auto&& fn) {
  try {
    fn();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(JsonReader, SyntaxErrorNamesLineAndColumn) {
  const std::string msg = error_of([] { parse_json("{\n  \"a\": 1,\n  \"b\": }\n", "t.json"); });
  EXPECT_NE(msg.find("t.json:3:"), std::string::npos) << msg;
}

// A number beyond a double is bad input like any other (the command fuzzer found it thrown
// as nlohmann's out_of_range, past every ConfigError handler).
TEST(JsonReader, ANumberBeyondADoubleNamesLineAndColumn) {
  const std::string msg = error_of([] { parse_json("{\n  \"speed_hz\": 1333e333\n}", "t.json"); });
  EXPECT_NE(msg.find("t.json:2:15: invalid JSON: number overflow"), std::string::npos) << msg;
  EXPECT_NE(error_of([] { parse_json("[-1e400", "b"); }).find("b:1:2:"), std::string::npos);
}

TEST(JsonReader, UnknownKeyNamesKeyAndLine) {
  const auto src = parse_json("{\n  \"a\": 1,\n  \"speed\": {\n    \"hzz\": 3\n  }\n}\n", "t.json");
  ObjectReader root(src, src.root, "");
  EXPECT_EQ(root.number("a"), 1.0);
  auto speed = root.object("speed");
  const std::string msg = error_of([&] { speed.finish(); });
  EXPECT_NE(msg.find("t.json:4: /speed/hzz: unknown key"), std::string::npos) << msg;
}

TEST(JsonReader, RangeAndTypeErrors) {
  const auto src = parse_json(R"({"a": -1, "b": "x", "c": 2.5})", "t.json");
  ObjectReader root(src, src.root, "");
  EXPECT_NE(error_of([&] { (void)root.number("a", kPositive); }).find("/a: must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)root.number("b"); }).find("/b: must be a number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)root.integer("c", 0, 10); }).find("/c: must be an integer"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)root.number("missing"); }).find("required key is missing"),
            std::string::npos);
  EXPECT_EQ(root.number("zz", 7.0), 7.0);
}

TEST(JsonReader, ChoiceListsAlternatives) {
  const auto src = parse_json(R"({"model": "Z"})", "t.json");
  ObjectReader root(src, src.root, "");
  const std::string msg = error_of([&] { (void)root.choice("model", {"A", "B"}); });
  EXPECT_NE(msg.find("must be one of \"A\", \"B\""), std::string::npos) << msg;
}

}  // namespace
}  // namespace ambd::config
