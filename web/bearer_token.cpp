#include "web/bearer_token.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "daemon/config/json_reader.hpp"

namespace ambd::web {
namespace {

constexpr std::size_t kMinTokenChars = 16;

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& why) {
  throw config::ConfigError("web token " + path.string() + ": " + why);
}

std::string random_hex(const std::filesystem::path& path, std::size_t bytes) {
  std::ifstream urandom("/dev/urandom", std::ios::binary);
  std::string raw(bytes, '\0');
  if (!urandom.read(raw.data(), static_cast<std::streamsize>(bytes))) {
    fail(path, "cannot read /dev/urandom to generate one");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (const char c : raw) {
    const auto b = static_cast<unsigned char>(c);
    hex += kHex[b >> 4];
    hex += kHex[b & 0xf];
  }
  return hex;
}

std::string create(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  const std::string token = random_hex(path, 32);
  // O_EXCL: never replaces a token another process wrote meanwhile; 0600 from the start.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) fail(path, std::string("cannot create: ") + std::strerror(errno));
  const std::string line = token + "\n";
  const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size()) &&
                  ::fsync(fd) == 0;
  const int write_errno = errno;
  ::close(fd);
  if (!ok) fail(path, std::string("cannot write: ") + std::strerror(write_errno));
  return token;
}

}  // namespace

std::string load_or_create_token(const std::filesystem::path& path, bool* created) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno != ENOENT) fail(path, std::string("cannot stat: ") + std::strerror(errno));
    if (created != nullptr) *created = true;
    return create(path);
  }
  if (created != nullptr) *created = false;
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    fail(path, "is readable by group or others (chmod 600 it)");
  }
  std::ifstream in(path);
  if (!in) fail(path, "cannot read");
  std::string token;
  in >> token;  // the first word: a trailing newline or spaces are not part of it
  if (token.size() < kMinTokenChars) {
    fail(path, "holds no token of at least " + std::to_string(kMinTokenChars) + " characters");
  }
  return token;
}

bool equal_in_constant_time(std::string_view a, std::string_view b) noexcept {
  // Every byte of the longer one is looked at whatever the contents.
  const std::size_t n = a.size() > b.size() ? a.size() : b.size();
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const auto x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const auto y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff = static_cast<unsigned char>(diff | (x ^ y));
  }
  return diff == 0;
}

bool FailedAttempts::blocked(const std::string& client, Clock::time_point now) {
  forget_old(now);
  const auto it = windows_.find(client);
  return it != windows_.end() && it->second.failures >= kMaxFailures;
}

void FailedAttempts::record_failure(const std::string& client, Clock::time_point now) {
  forget_old(now);
  Window& w = windows_[client];
  if (w.failures == 0) w.start = now;
  ++w.failures;
}

void FailedAttempts::forget_old(Clock::time_point now) {
  for (auto it = windows_.begin(); it != windows_.end();) {
    it = now - it->second.start >= kWindow ? windows_.erase(it) : std::next(it);
  }
}

}  // namespace ambd::web
