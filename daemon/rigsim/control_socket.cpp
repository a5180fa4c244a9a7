#include "daemon/rigsim/control_socket.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>
#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace ambd::rigsim {

ControlSocket::ControlSocket(const daemon::can::UdpEndpoint& endpoint) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(endpoint.port);
  const std::string where = endpoint.host + ":" + std::to_string(endpoint.port);
  if (inet_pton(AF_INET, endpoint.host.c_str(), &a.sin_addr) != 1) {
    throw std::runtime_error("--control " + where + ": not a numeric IPv4 address");
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0 || ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int err = errno;
    if (fd_ >= 0) ::close(fd_);
    throw std::runtime_error("--control " + where + ": " + std::strerror(err));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len) == 0) {
    port_ = ntohs(bound.sin_port);
  }
}

ControlSocket::~ControlSocket() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<std::string> ControlSocket::poll() {
  std::array<char, 2048> buffer{};
  const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT);
  if (n <= 0) return std::nullopt;
  return std::string(buffer.data(), static_cast<std::size_t>(n));
}

}  // namespace ambd::rigsim
