#include "daemon/rig/udp_can_link.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "daemon/rig/can_send_result.hpp"
#include "daemon/rig/monotonic_clock.hpp"

namespace ambd::daemon::can {
namespace {

sockaddr_in address_of(const UdpEndpoint& endpoint, const char* what) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(endpoint.port);
  if (inet_pton(AF_INET, endpoint.host.c_str(), &a.sin_addr) != 1) {
    throw std::runtime_error(std::string("UDP CAN link: ") + what + " address \"" + endpoint.host +
                             "\" is not a numeric IPv4 address");
  }
  return a;
}

}  // namespace

UdpCanLink::UdpCanLink(const UdpLinkConfig& config) {
  const sockaddr_in local = address_of(config.local, "local");
  const sockaddr_in peer = address_of(config.peer, "peer");
  if (config.peer.port == 0) throw std::runtime_error("UDP CAN link: the peer's port is 0");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0)
    throw std::runtime_error(std::string("UDP CAN link: socket: ") + std::strerror(errno));
  const auto fail = [this](const std::string& what, const UdpEndpoint& e) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("UDP CAN link: " + what + " " + e.host + ":" + std::to_string(e.port) +
                             ": " + std::strerror(err));
  };
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    fail("bind", config.local);
  }
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&peer), sizeof peer) != 0) {
    fail("connect to", config.peer);
  }
  sockaddr_in bound{};
  socklen_t bound_len = sizeof bound;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &bound_len) == 0) {
    local_port_ = ntohs(bound.sin_port);
  }
  std::snprintf(name_.data(), name_.size(), "udp:%s:%u", config.peer.host.c_str(),
                static_cast<unsigned>(config.peer.port));
}

UdpCanLink::~UdpCanLink() {
  if (fd_ >= 0) ::close(fd_);
}

LinkStatus UdpCanLink::send(const CanFrame& frame) noexcept {
  std::array<std::uint8_t, cannelloni::kHeaderBytes + cannelloni::kMaxFrameBytes> datagram{};
  const std::size_t n =
      cannelloni::encode(std::span<const CanFrame>(&frame, 1), send_seq_, datagram);
  if (n == 0) {
    ++health_.send_errors;
    return LinkStatus::kError;
  }
  // ECONNREFUSED (the peer is not listening yet) is an error like any other.
  const LinkStatus status =
      count_send_result(::send(fd_, datagram.data(), n, MSG_DONTWAIT | MSG_NOSIGNAL), n, health_);
  if (status == LinkStatus::kOk) ++send_seq_;
  return status;
}

bool UdpCanLink::read_datagram() noexcept {
  for (;;) {
    const ssize_t n = ::recv(fd_, buffer_.data(), buffer_.size(), MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return false;
      if (errno == EINTR) continue;
      // ECONNREFUSED after our own send to a closed port: reported once per ICMP, not data.
      ++health_.receive_errors;
      return false;
    }
    if (static_cast<std::size_t>(n) > buffer_.size()) {  // truncated: more than any frame set
      ++health_.malformed;
      continue;
    }
    buffer_bytes_ = static_cast<std::size_t>(n);
    reader_ =
        cannelloni::DatagramReader(std::span<const std::uint8_t>(buffer_.data(), buffer_bytes_));
    datagram_time_ns_ = monotonic_ns();
    reading_ = true;
    return true;
  }
}

LinkStatus UdpCanLink::receive(ReceivedFrame& out) noexcept {
  for (;;) {
    if (!reading_ && !read_datagram()) return LinkStatus::kNoFrame;
    switch (reader_.next(out.frame)) {
      case cannelloni::ReadStatus::kFrame:
        out.rx_time_ns = datagram_time_ns_;
        ++health_.frames_received;
        reading_ = !reader_.done();
        return LinkStatus::kOk;
      case cannelloni::ReadStatus::kForeign:
        ++health_.malformed;
        break;
      case cannelloni::ReadStatus::kMalformed:
        ++health_.malformed;
        reading_ = false;
        break;
      case cannelloni::ReadStatus::kEnd:
        reading_ = false;
        break;
    }
  }
}

bool UdpCanLink::wait_for_frame(std::int64_t deadline_ns) noexcept {
  for (;;) {
    if (reading_) return true;  // frames left in the datagram being read
    const std::int64_t left_ns = deadline_ns - monotonic_ns();
    if (left_ns <= 0) return false;
    pollfd p{.fd = fd_, .events = POLLIN, .revents = 0};
    const timespec timeout{.tv_sec = static_cast<time_t>(left_ns / 1'000'000'000),
                           .tv_nsec = static_cast<long>(left_ns % 1'000'000'000)};
    const int r = ::ppoll(&p, 1, &timeout, nullptr);
    if (r > 0) return true;
    if (r == 0) return false;
    if (errno != EINTR) return false;
  }
}

}  // namespace ambd::daemon::can
