#pragma once
// The records' one way to report a failed system call on a file: std::system_error of errno,
// its message naming the call and the path ("fsync /var/log/ambd/events.jsonl: ...").
#include <cerrno>
#include <filesystem>
#include <string>
#include <system_error>

namespace ambd::daemon {

/// Throws at once, with errno as the failed call left it.
[[noreturn]] inline void throw_system_error(const char* call, const std::filesystem::path& path) {
  throw std::system_error(errno, std::generic_category(), std::string(call) + " " + path.string());
}

}  // namespace ambd::daemon
