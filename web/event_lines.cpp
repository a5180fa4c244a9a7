#include "web/event_lines.hpp"

#include <fstream>

namespace ambd::web {

EventLines read_event_lines(const std::filesystem::path& path, std::uint64_t since,
                            std::uint64_t max_lines) {
  EventLines out;
  out.next = since;
  out.json_array.push_back('[');
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::uint64_t number = 0;
  while (out.count < max_lines && std::getline(in, line)) {
    if (in.eof()) break;  // no '\n' after it: still being written
    if (++number <= since) continue;
    if (out.count > 0) out.json_array.push_back(',');
    out.json_array.append(line);
    ++out.count;
    out.next = number;
  }
  out.json_array.push_back(']');
  return out;
}

}  // namespace ambd::web
