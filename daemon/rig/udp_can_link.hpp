#pragma once
// The UDP tunnel: CAN frames in cannelloni's datagrams (daemon/rig/cannelloni_format.hpp)
// between this end and one peer: a remote rig, cannelloni bridging a real bus, amb-rig-sim,
// a test. The socket is connect()ed to the peer, so the kernel drops datagrams from anyone
// else. One frame per datagram out (a period's frames are a few, and a lost datagram then
// loses one frame, which the receiver's sequence check classifies); any number in.
#include <array>
#include <cstdint>
#include <string>

#include "daemon/rig/can_link.hpp"
#include "daemon/rig/cannelloni_format.hpp"

namespace ambd::daemon::can {

struct UdpEndpoint {
  std::string host = "127.0.0.1";  ///< a numeric IPv4 address
  std::uint16_t port = 0;
};

struct UdpLinkConfig {
  UdpEndpoint local{};  ///< where this end listens (port 0: any free port)
  UdpEndpoint peer{};   ///< where frames go, and the only sender taken
};

class UdpCanLink final : public CanLink {
 public:
  /// Opens, binds and connects the socket; throws std::runtime_error naming the address and
  /// the system's reason (start-up, not the RT thread).
  explicit UdpCanLink(const UdpLinkConfig& config);
  ~UdpCanLink() override;

  LinkStatus send(const CanFrame& frame) noexcept override;
  LinkStatus receive(ReceivedFrame& out) noexcept override;
  bool wait_for_frame(std::int64_t deadline_ns) noexcept override;
  [[nodiscard]] LinkHealth health() const noexcept override { return health_; }
  [[nodiscard]] const char* name() const noexcept override { return name_.data(); }

  /// The port this end is bound to (the one chosen, for local port 0).
  [[nodiscard]] std::uint16_t local_port() const noexcept { return local_port_; }

 private:
  /// Reads the next datagram into buffer_ if one waits; false if none.
  bool read_datagram() noexcept;

  int fd_ = -1;
  std::uint16_t local_port_ = 0;
  std::uint8_t send_seq_ = 0;
  std::array<char, 64> name_{};
  // The datagram being read: cannelloni may put many frames in one.
  std::array<std::uint8_t, 2048> buffer_{};
  std::size_t buffer_bytes_ = 0;
  cannelloni::DatagramReader reader_{std::span<const std::uint8_t>{}};
  bool reading_ = false;
  std::int64_t datagram_time_ns_ = 0;
  LinkHealth health_{};
};

}  // namespace ambd::daemon::can
