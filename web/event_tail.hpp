#pragma once
// The event log's new lines as they are written (the stream's "event" messages): the file is
// read from where the last call stopped, never from the start again. Lines already in the file
// when the tail opens are counted, not returned (GET /api/v1/events serves the history), so
// each line's number is the one /api/v1/events?since= counts. A file that shrank (replaced) is
// read from its start.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace ambd::web {

struct EventLine {
  std::uint64_t number = 0;  ///< 1 for the file's first line
  std::string json;          ///< the line, one JSON object
};

class EventTail {
 public:
  explicit EventTail(std::filesystem::path path);
  /// The complete lines written since the last call, at most max_lines (the rest next time).
  [[nodiscard]] std::vector<EventLine> poll(std::size_t max_lines);

 private:
  void scan(std::size_t max_lines, std::vector<EventLine>* out);
  std::filesystem::path path_;
  std::uint64_t offset_ = 0;  // bytes of whole lines consumed
  std::uint64_t lines_ = 0;
};

}  // namespace ambd::web
