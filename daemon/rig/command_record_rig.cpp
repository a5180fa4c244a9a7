#include "daemon/rig/command_record_rig.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <new>
#include <system_error>

namespace ambd::daemon {
namespace {

[[noreturn]] void fail(const char* call, const std::string& path) {
  throw std::system_error(errno, std::generic_category(), std::string(call) + " " + path);
}

}  // namespace

CommandRecordRig::CommandRecordRig(Rig& inner, const std::string& path) : ForwardingRig(inner) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("open", path);
  if (::ftruncate(fd, sizeof(RigCommandRecord)) != 0) {
    const int err = errno;
    (void)::close(fd);
    errno = err;
    fail("ftruncate", path);
  }
  void* p = ::mmap(nullptr, sizeof(RigCommandRecord), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  const int err = errno;
  (void)::close(fd);  // the mapping keeps the file
  if (p == MAP_FAILED) {
    errno = err;
    fail("mmap", path);
  }
  record_ = new (p) RigCommandRecord{};
  record_->axes = static_cast<std::uint32_t>(inner.axes());
}

CommandRecordRig::~CommandRecordRig() {
  (void)::munmap(record_, sizeof(RigCommandRecord));
}

RigStatus CommandRecordRig::write(const RigCommand& command) noexcept {
  RigCommandRecord& r = *record_;
  r.coils_on = command.coils_on ? 1U : 0U;
  for (std::size_t a = 0; a < control::kMaxAxes; ++a) {
    r.current_ref_A[a] = command.current_ref_A[a];
    r.axis_coils_on[a] = command.axis_coils_on[a] ? 1U : 0U;
  }
  r.writes = r.writes + 1;
  return inner().write(command);
}

}  // namespace ambd::daemon
