#pragma once
// GET /api/v1/events?since=N: the event log's lines after line N (JSON Lines, one event each).
#include <cstdint>
#include <filesystem>
#include <string>

namespace ambd::web {

struct EventLines {
  std::string json_array;  ///< "[line, line, ...]" (each line is one JSON object)
  std::uint64_t count = 0;
  std::uint64_t next = 0;  ///< the since= that asks for the lines after these
};

/// At most max_lines complete lines after the first since of path (a last line not yet
/// ended by '\n' is left for the next call). A file that cannot be opened gives none.
[[nodiscard]] EventLines read_event_lines(const std::filesystem::path& path, std::uint64_t since,
                                          std::uint64_t max_lines);

}  // namespace ambd::web
