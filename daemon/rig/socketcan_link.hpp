#pragma once
// The SocketCAN link: a local CAN or CAN FD adapter through the kernel's raw CAN socket
// (AF_CAN, CAN_RAW). The kernel does the work it can do better than the loop: it filters the
// identifiers we take (CAN_RAW_FILTER: the other node's frames, nothing else wakes the loop),
// drops our own frames (CAN_RAW_RECV_OWN_MSGS off), stamps each frame's arrival
// (SO_TIMESTAMPNS), and reports the controller's state as error frames (CAN_RAW_ERR_FILTER),
// which health() reads as bus-off, error passive/warning, restarts and TX timeouts.
// docs/rig-protocol.md, "Transports", says what each error means and what the daemon does.
#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "daemon/rig/can_link.hpp"
#include "daemon/rig/can_spec.hpp"

namespace ambd::daemon::can {

struct SocketCanConfig {
  std::string interface = "can0";
  /// CAN FD (the protocol's FD variant): the socket takes and sends FD frames, and the
  /// interface must be FD-capable (MTU 72). Classic: classic frames only.
  bool fd = false;
  /// The identifiers (11-bit) to receive: the kernel's filter. Empty: none.
  std::vector<std::uint32_t> accept_ids;
  /// The socket's send buffer [bytes] (SO_SNDBUF; the kernel doubles it and has a minimum);
  /// 0: the kernel's default. A test's knob to make EAGAIN reachable.
  int send_buffer_bytes = 0;
};

/// The protocol's identifiers that sender sends on a bus of this variant (config/rig.dbc via
/// all_layouts()): the CAN rig accepts accept_ids = frames_sent_by(Node::kRig, variant).
[[nodiscard]] std::vector<std::uint32_t> frames_sent_by(Node sender, Variant variant);

/// Opening the link failed for a reason of the machine's set-up, not of the bus: the daemon
/// refuses to start (exit code 2) with what(). The two kinds below; anything else (a refused
/// option, an interface that is down or not FD-capable) is this type itself.
class SocketCanSetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// The kernel has no CAN (socket(PF_CAN) fails with EAFNOSUPPORT or EPROTONOSUPPORT).
class CanUnavailableError : public SocketCanSetupError {
 public:
  CanUnavailableError();
};
/// The interface does not exist, or is not a CAN interface.
class CanInterfaceError : public SocketCanSetupError {
 public:
  using SocketCanSetupError::SocketCanSetupError;
};

/// The message of CanUnavailableError (issue 13's wording; the docs quote it).
inline constexpr const char* kCanUnavailableMessage =
    "AF_CAN not available: load can, can_raw and your adapter's driver, or use the sim rig";

class SocketCanLink final : public CanLink {
 public:
  /// Opens the raw CAN socket on config.interface: throws CanUnavailableError,
  /// CanInterfaceError ("can0: no such CAN interface") or SocketCanSetupError (an FD config on
  /// a classic-only interface, an interface that is down, a refused socket option), each
  /// naming the interface (start-up, not the RT thread).
  explicit SocketCanLink(const SocketCanConfig& config);
  ~SocketCanLink() override;

  /// A frame the variant cannot carry (an FD frame or more than 8 bytes on classic) is kError
  /// without a system call, as is any send while the controller is bus-off.
  LinkStatus send(const CanFrame& frame) noexcept override;
  LinkStatus receive(ReceivedFrame& out) noexcept override;
  /// True only for a data frame: error frames that wake the wait are read into health() on
  /// the way, and the wait goes on until its deadline.
  bool wait_for_frame(std::int64_t deadline_ns) noexcept override;
  [[nodiscard]] LinkHealth health() const noexcept override { return health_; }
  [[nodiscard]] const char* name() const noexcept override { return name_.data(); }

 private:
  /// Reads the socket until a data frame is waiting in pending_ (true) or nothing is left.
  bool fill_pending() noexcept;
  void take_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept;

  int fd_ = -1;
  bool fd_frames_ = false;
  std::array<char, 40> name_{};
  ReceivedFrame pending_{};
  bool has_pending_ = false;
  LinkHealth health_{};
};

/// The same link as a CanLink, for the rig factory.
[[nodiscard]] inline std::unique_ptr<CanLink> open_socketcan_link(const SocketCanConfig& config) {
  return std::make_unique<SocketCanLink>(config);
}

}  // namespace ambd::daemon::can
