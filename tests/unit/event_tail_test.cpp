// The stream's event tail: only lines written after it opened, numbered as /api/v1/events
// counts them, a half-written line left for later, a replaced (shorter) file read from its start.
#include "web/event_tail.hpp"

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

namespace {

TEST(EventTail, NewWholeLinesNumberedFromTheFileStart) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("ambd_event_tail_" + std::to_string(::getpid()) + ".jsonl");
  { std::ofstream(path) << "{\"a\":1}\n{\"a\":2}\n"; }
  ambd::web::EventTail tail(path);
  EXPECT_TRUE(tail.poll(10).empty());
  { std::ofstream(path, std::ios::app) << "{\"a\":3}\n{\"a\":"; }
  auto lines = tail.poll(10);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].number, 3u);
  EXPECT_EQ(lines[0].json, "{\"a\":3}");
  { std::ofstream(path, std::ios::app) << "4}\n{\"a\":5}\n"; }
  lines = tail.poll(1);  // at most one now, the other next time
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].json, "{\"a\":4}");
  lines = tail.poll(10);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].number, 5u);
  { std::ofstream(path) << "{\"b\":1}\n"; }  // replaced by a shorter file
  lines = tail.poll(10);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].number, 1u);
  std::filesystem::remove(path);
}

}  // namespace
