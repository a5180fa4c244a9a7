#pragma once
// What a CanLink's non-blocking write returned, as a LinkStatus, counted in its health: one
// reading of errno for every link (SocketCAN, the UDP tunnel). Real-time safe.
#include <sys/types.h>

#include <cerrno>
#include <cstddef>

#include "daemon/rig/can_link.hpp"

namespace ambd::daemon::can {

/// sent: write(2)'s or send(2)'s return for size bytes (errno read when it is negative).
[[nodiscard]] inline LinkStatus count_send_result(ssize_t sent, std::size_t size,
                                                  LinkHealth& health) noexcept {
  if (sent == static_cast<ssize_t>(size)) {
    ++health.frames_sent;
    return LinkStatus::kOk;
  }
  // EAGAIN: the socket's send buffer is full (frames queued below it, in the qdisc or the
  // driver); ENOBUFS: a queue below dropped the frame. Neither waits.
  if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    ++health.send_busy;
    return LinkStatus::kBusy;
  }
  ++health.send_errors;
  return LinkStatus::kError;
}

}  // namespace ambd::daemon::can
