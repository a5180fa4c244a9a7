#pragma once
// amb-rig-sim's control port: a UDP socket a test sends bus faults to, one JSON object per
// datagram (fault_schedule.hpp), read without waiting once per control period. Kept apart
// from the CAN link so that a fault on the bus (a bus-off closes the link) never cuts the
// test's way to end it.
#include <cstdint>
#include <optional>
#include <string>

#include "daemon/rig/udp_can_link.hpp"

namespace ambd::rigsim {

class ControlSocket {
 public:
  /// Binds endpoint (a numeric IPv4 address); throws std::runtime_error naming it.
  explicit ControlSocket(const daemon::can::UdpEndpoint& endpoint);
  ~ControlSocket();
  ControlSocket(const ControlSocket&) = delete;
  ControlSocket& operator=(const ControlSocket&) = delete;

  /// The next datagram's text, if one waits.
  [[nodiscard]] std::optional<std::string> poll();
  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace ambd::rigsim
