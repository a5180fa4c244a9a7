#pragma once
// The service manager's end of sd_notify(3) for tests: a real unix datagram socket bound to a
// file, given to the code under test as NOTIFY_SOCKET (with WATCHDOG_USEC), exactly as systemd
// does. Used by the unit tests of daemon/systemd_notify and the integration tests of `ambd run`.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace ambd::test {

/// Sets an environment variable for the scope, restoring the previous value (or its absence).
class ScopedEnv {
 public:
  ScopedEnv(std::string name, const std::string& value) : name_(std::move(name)) {
    if (const char* old = std::getenv(name_.c_str())) old_ = old;
    setenv(name_.c_str(), value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_.c_str(), old_->c_str(), 1);
    } else {
      unsetenv(name_.c_str());
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

/// A bound SOCK_DGRAM socket at a fresh path (per process and instance), unlinked on exit.
class NotifySocket {
 public:
  NotifySocket() {
    static std::atomic<int> instance{0};
    path_ = (std::filesystem::temp_directory_path() /
             ("ambd_notify_" + std::to_string(getpid()) + "_" + std::to_string(instance++)))
                .string();
    std::filesystem::remove(path_);
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (fd_ < 0 || path_.size() >= sizeof addr.sun_path) return;
    std::memcpy(addr.sun_path, path_.c_str(), path_.size() + 1);
    bound_ = bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~NotifySocket() {
    if (fd_ >= 0) close(fd_);
    std::filesystem::remove(path_);
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  [[nodiscard]] bool ok() const { return bound_; }
  [[nodiscard]] const std::string& path() const { return path_; }

  /// The next datagram, waiting at most timeout_ms; nothing if none came.
  std::optional<std::string> receive(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return std::nullopt;
    char buf[4096];
    const ssize_t n = recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0) return std::nullopt;
    return std::string(buf, static_cast<std::size_t>(n));
  }

  /// Every datagram already queued. (The kernel queues only net.unix.max_dgram_qlen of them,
  /// 10 by default, before the sender blocks: drain often.)
  std::vector<std::string> drain() {
    std::vector<std::string> out;
    while (auto m = receive(0)) out.push_back(std::move(*m));
    return out;
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

/// One notification as received, with when.
struct Notification {
  double t_s = 0.0;  ///< since the collector started
  std::string text;
};

/// Reads a NotifySocket on its own thread, so a sender in another process never blocks on a
/// full queue, and keeps every datagram with its arrival time.
class NotifyCollector {
 public:
  explicit NotifyCollector(NotifySocket& socket)
      : socket_(socket), start_(std::chrono::steady_clock::now()), thread_([this] { loop(); }) {}
  ~NotifyCollector() {
    stop_ = true;
    thread_.join();
  }
  NotifyCollector(const NotifyCollector&) = delete;
  NotifyCollector& operator=(const NotifyCollector&) = delete;

  [[nodiscard]] std::vector<Notification> received() const {
    const std::lock_guard lock(mutex_);
    return received_;
  }
  [[nodiscard]] double now_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  /// Waits until a datagram containing text arrives (true) or timeout_s passes (false).
  bool wait_for(const std::string& text, double timeout_s) const {
    const double until = now_s() + timeout_s;
    while (now_s() < until) {
      for (const Notification& n : received()) {
        if (n.text.find(text) != std::string::npos) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

 private:
  void loop() {
    while (!stop_) {
      if (auto m = socket_.receive(20)) {
        const std::lock_guard lock(mutex_);
        received_.push_back({now_s(), std::move(*m)});
      }
    }
  }

  NotifySocket& socket_;
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex mutex_;
  std::vector<Notification> received_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// How many of the notifications carry the line "assignment" (e.g. "WATCHDOG=1").
inline std::size_t count_lines(const std::vector<Notification>& all, const std::string& line) {
  std::size_t n = 0;
  for (const Notification& m : all) {
    std::size_t pos = 0;
    while (pos <= m.text.size()) {
      const std::size_t end = std::min(m.text.find('\n', pos), m.text.size());
      if (m.text.compare(pos, end - pos, line) == 0) ++n;
      pos = end + 1;
    }
  }
  return n;
}

}  // namespace ambd::test
