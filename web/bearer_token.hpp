#pragma once
// The web API's bearer token (docs/web-api.md, "Security"): one secret in a file of mode 0600,
// generated from /dev/urandom at the first start; writes need "Authorization: Bearer <it>".
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

namespace ambd::web {

/// The token in path, or a new one (32 random bytes as 64 hex digits) written there with mode
/// 0600 if there is no file; *created says which. Throws config::ConfigError naming the file
/// if it cannot be read or written, is readable by group or others, or holds no token of at
/// least 16 characters.
[[nodiscard]] std::string load_or_create_token(const std::filesystem::path& path, bool* created);

/// a == b in a time that depends on their lengths only, not on where they differ.
[[nodiscard]] bool equal_in_constant_time(std::string_view a, std::string_view b) noexcept;

/// Failed token attempts per client address: after kMaxFailures within kWindow, that address
/// is refused (429) until the window has passed. One thread (the server's).
class FailedAttempts {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr int kMaxFailures = 5;
  static constexpr std::chrono::seconds kWindow{60};

  [[nodiscard]] bool blocked(const std::string& client, Clock::time_point now);
  void record_failure(const std::string& client, Clock::time_point now);

 private:
  struct Window {
    Clock::time_point start{};
    int failures = 0;
  };
  void forget_old(Clock::time_point now);
  std::map<std::string, Window> windows_;
};

}  // namespace ambd::web
