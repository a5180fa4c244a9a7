#include "daemon/rt/rt_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace ambd::daemon {
namespace {

std::string failed(const char* what, int error) {
  return std::string(what) + ": " + std::strerror(error);
}

// Touch the stack the loop will use, so its pages are mapped (and locked) before the first
// period instead of faulting in during one.
[[gnu::noinline]] void prefault_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 16 * 1024;
  unsigned char chunk[kChunk];
  for (std::size_t i = 0; i < kChunk; i += 4096) chunk[i] = 0;
  // The compiler must believe the writes are read, or it drops them and the array.
  asm volatile("" : : "r"(chunk) : "memory");
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
}

}  // namespace

RtSetupResult setup_realtime_thread(const RtSetupRequest& request) {
  RtSetupResult r;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    r.memory_locked = true;
  } else {
    r.problems.push_back(failed("mlockall(MCL_CURRENT | MCL_FUTURE)", errno));
  }
  prefault_stack(request.prefault_stack_bytes);

  if (request.cpu < 0) {
    r.pinned = true;
  } else {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(request.cpu), &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (err == 0) {
      r.pinned = true;
    } else {
      r.problems.push_back(failed(("pin to cpu " + std::to_string(request.cpu)).c_str(), err));
    }
  }

  sched_param param{};
  param.sched_priority = request.priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (err == 0) {
    int policy = 0;
    sched_param got{};
    const int gerr = pthread_getschedparam(pthread_self(), &policy, &got);
    if (gerr == 0 && policy == SCHED_FIFO && got.sched_priority == request.priority) {
      r.fifo = true;
      r.priority = got.sched_priority;
    } else {
      r.problems.push_back(gerr != 0 ? failed("pthread_getschedparam", gerr)
                                     : std::string("SCHED_FIFO set but not in effect"));
    }
  } else {
    r.problems.push_back(
        failed(("SCHED_FIFO priority " + std::to_string(request.priority)).c_str(), err));
  }
  return r;
}

}  // namespace ambd::daemon
