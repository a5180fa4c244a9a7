#pragma once
// A CAN bus as the CAN rig sees it: frames out, frames in, the bus's health. Implementations:
// SocketCAN (daemon/rig/socketcan_link.hpp, a local adapter) and the UDP tunnel
// (daemon/rig/udp_can_link.hpp, cannelloni's datagram format: a remote rig, a
// hardware-in-the-loop bench, amb-rig-sim, the tests). Opening a link (its constructor or
// factory) is start-up work and may throw; every method below is called from the RT thread
// once or a few times per period and is real-time safe: non-blocking system calls only, no
// allocation, no exceptions.
#include <cstdint>

#include "daemon/rig/can_frame.hpp"

namespace ambd::daemon::can {

enum class LinkStatus : std::uint8_t {
  kOk,       ///< sent, or a frame was received
  kNoFrame,  ///< receive: nothing is waiting (not an error)
  /// send: the link's queue is full (EAGAIN, ENOBUFS): the frame was not sent. Counted; a
  /// persistent run of them is a link fault for the rig to judge.
  kBusy,
  kError,  ///< a system call failed otherwise, or the link is down (bus-off): counted
};

/// A received frame and when it arrived: CLOCK_MONOTONIC [ns] (daemon/rig/monotonic_clock.hpp),
/// the kernel's receive timestamp where the link has one, else the time receive() read it.
struct ReceivedFrame {
  CanFrame frame{};
  std::int64_t rx_time_ns = 0;
};

/// What the link knows of its bus (SocketCAN's error frames; the UDP tunnel has no bus state
/// and reports only its counters).
struct LinkHealth {
  bool bus_off = false;        ///< the controller left the bus (too many errors)
  bool error_passive = false;  ///< error counters above 127: the node may not signal errors
  bool error_warning = false;  ///< error counters above 96
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t send_busy = 0;    ///< kBusy results
  std::uint64_t send_errors = 0;  ///< kError results of send
  std::uint64_t receive_errors = 0;
  /// Datagrams or frames that were not a well-formed frame (the UDP tunnel: a bad header,
  /// a truncated frame; SocketCAN: a short read): dropped and counted, the link goes on.
  std::uint64_t malformed = 0;
  std::uint64_t error_frames = 0;  ///< SocketCAN error frames seen
  std::uint64_t restarts = 0;      ///< the controller restarted after bus-off
  std::uint64_t tx_timeouts = 0;   ///< the controller reported a transmit timeout
};

class CanLink {
 public:
  virtual ~CanLink() = default;
  CanLink() = default;
  CanLink(const CanLink&) = delete;
  CanLink& operator=(const CanLink&) = delete;

  /// Queues one frame for the bus without waiting.
  virtual LinkStatus send(const CanFrame& frame) noexcept = 0;
  /// Takes the oldest waiting frame without waiting: kOk (out filled) or kNoFrame. Frames
  /// that are not data frames (error frames) update health() and are not returned.
  virtual LinkStatus receive(ReceivedFrame& out) noexcept = 0;
  /// Waits until a frame is waiting or CLOCK_MONOTONIC reaches deadline_ns, whichever is
  /// first (poll(2) with a timeout): true if a frame is waiting. The rig-paced loop's wait for
  /// its sensor frame; real-time safe in that it allocates nothing and returns by the deadline.
  virtual bool wait_for_frame(std::int64_t deadline_ns) noexcept = 0;
  [[nodiscard]] virtual LinkHealth health() const noexcept = 0;
  /// "socketcan:can0", "udp:127.0.0.1:20000": for logs and status.
  [[nodiscard]] virtual const char* name() const noexcept = 0;
};

}  // namespace ambd::daemon::can
