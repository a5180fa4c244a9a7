#include "daemon/records/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <string>
#include <system_error>

#include "daemon/records/system_error.hpp"

namespace ambd::daemon {
namespace {

// Closes the descriptor on every path out, so an exception leaks nothing.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) (void)::close(fd_);
  }
  [[nodiscard]] int get() const { return fd_; }
  // close(2) can report a deferred write error: it is checked on the normal path.
  int release_and_close() {
    const int fd = fd_;
    fd_ = -1;
    return ::close(fd);
  }

 private:
  int fd_;
};

void write_all(int fd, std::string_view content, const std::filesystem::path& path) {
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_system_error("write", path);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

}  // namespace

void fsync_directory(const std::filesystem::path& dir) {
  const std::filesystem::path d = dir.empty() ? std::filesystem::path(".") : dir;
  Fd fd(::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (fd.get() < 0) throw_system_error("open", d);
  if (::fsync(fd.get()) != 0) throw_system_error("fsync", d);
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path dir = path.parent_path();
  // A name of this process and call: two writers of one path (two daemons started on one
  // state directory, say) each rename a whole file of their own, never one they both wrote.
  static std::atomic<std::uint64_t> serial{0};
  // Appended piece by piece: g++ 12 at -O3 warns (-Wrestrict, a false positive) on
  // "literal" + std::string&&.
  std::string name = ".";
  name += path.filename().string();
  name += '.';
  name += std::to_string(::getpid());
  name += '.';
  name += std::to_string(serial.fetch_add(1));
  name += ".tmp";
  const std::filesystem::path tmp = dir / name;
  Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0) throw_system_error("open", tmp);
  write_all(fd.get(), content, tmp);
  if (::fsync(fd.get()) != 0) throw_system_error("fsync", tmp);
  if (fd.release_and_close() != 0) throw_system_error("close", tmp);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    (void)::unlink(tmp.c_str());
    errno = err;
    throw_system_error("rename", path);
  }
  fsync_directory(dir);
}

bool read_whole_file(const std::filesystem::path& path, std::string& content) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) {
    if (errno == ENOENT) return false;
    throw_system_error("open", path);
  }
  content.clear();
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_system_error("read", path);
    }
    if (n == 0) break;
    content.append(buf, static_cast<std::size_t>(n));
  }
  return true;
}

}  // namespace ambd::daemon
