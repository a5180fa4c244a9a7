#pragma once
// printf-style formatting into a std::string (g++ 12 has no std::format), for the verdicts and
// reports the design and analysis code writes. Allocates: off the RT thread only.
#include <cstdio>
#include <string>

namespace ambd::control {

/// fmt with args, as snprintf would print it, whole (no line-length limit).
template <class... Args>
[[nodiscard]] std::string format_text(const char* fmt, Args... args) {
  const int n = std::snprintf(nullptr, 0, fmt, args...);
  if (n <= 0) return {};
  std::string text(static_cast<std::size_t>(n) + 1, '\0');
  std::snprintf(text.data(), text.size(), fmt, args...);
  text.resize(static_cast<std::size_t>(n));
  return text;
}

}  // namespace ambd::control
