#include "web/event_tail.hpp"

#include <fstream>
#include <limits>
#include <system_error>

namespace ambd::web {

EventTail::EventTail(std::filesystem::path path) : path_(std::move(path)) {
  scan(std::numeric_limits<std::size_t>::max(), nullptr);
}

std::vector<EventLine> EventTail::poll(std::size_t max_lines) {
  std::vector<EventLine> out;
  scan(max_lines, &out);
  return out;
}

void EventTail::scan(std::size_t max_lines, std::vector<EventLine>* out) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path_, ec);
  if (ec) return;  // not there (yet)
  if (size < offset_) offset_ = lines_ = 0;
  if (size == offset_) return;
  std::ifstream in(path_, std::ios::binary);
  if (!in) return;
  in.seekg(static_cast<std::streamoff>(offset_));
  std::string line;
  std::size_t taken = 0;
  while (taken < max_lines && std::getline(in, line)) {
    if (in.eof()) break;  // no '\n' after it: still being written
    offset_ += line.size() + 1;
    ++lines_;
    if (out != nullptr) {
      out->push_back(EventLine{lines_, line});
      ++taken;
    }
  }
}

}  // namespace ambd::web
