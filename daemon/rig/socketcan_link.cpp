#include "daemon/rig/socketcan_link.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "daemon/rig/can_codec.hpp"
#include "daemon/rig/can_send_result.hpp"
#include "daemon/rig/monotonic_clock.hpp"

namespace ambd::daemon::can {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

std::int64_t ns_of(const timespec& t) noexcept {
  return static_cast<std::int64_t>(t.tv_sec) * kNsPerS + t.tv_nsec;
}

// The error classes that change what health() says; bus errors (arbitration lost, protocol
// violations, no ACK) are not subscribed: on a noisy bus they would wake the loop for each.
constexpr can_err_mask_t kErrorMask =
    CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;

}  // namespace

CanUnavailableError::CanUnavailableError() : SocketCanSetupError(kCanUnavailableMessage) {}

std::vector<std::uint32_t> frames_sent_by(Node sender, Variant variant) {
  std::vector<std::uint32_t> ids;
  for (const FrameLayout& layout : all_layouts()) {
    if (layout.frame.sender == sender && layout.frame.variant == variant) {
      ids.push_back(layout.frame.id);
    }
  }
  return ids;
}

SocketCanLink::SocketCanLink(const SocketCanConfig& config) : fd_frames_(config.fd) {
  const std::string& ifname = config.interface;
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) {
    throw CanInterfaceError("SocketCAN: interface name \"" + ifname +
                            "\" is empty or longer than " + std::to_string(IFNAMSIZ - 1) +
                            " characters");
  }
  for (const std::uint32_t id : config.accept_ids) {
    if (id > CAN_SFF_MASK) {
      throw SocketCanSetupError(ifname + ": identifier " + std::to_string(id) +
                                " to accept is not an 11-bit identifier");
    }
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    // EAFNOSUPPORT: no can.ko; EPROTONOSUPPORT: can.ko without can_raw.ko.
    if (errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT) throw CanUnavailableError();
    throw SocketCanSetupError(ifname +
                              ": socket(PF_CAN, SOCK_RAW, CAN_RAW): " + std::strerror(errno));
  }
  // From here on a failure closes the socket before it throws.
  const auto fail = [this](auto error) {
    ::close(fd_);
    fd_ = -1;
    throw error;
  };
  const auto system_error = [&](const char* what) {
    return SocketCanSetupError(ifname + ": " + what + ": " + std::strerror(errno));
  };

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size() + 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) != 0) {
    if (errno == ENODEV) fail(CanInterfaceError(ifname + ": no such CAN interface"));
    fail(system_error("SIOCGIFINDEX"));
  }
  const int ifindex = ifr.ifr_ifindex;
  if (::ioctl(fd_, SIOCGIFHWADDR, &ifr) != 0) fail(system_error("SIOCGIFHWADDR"));
  if (ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    fail(CanInterfaceError(ifname + ": not a CAN interface (link type " +
                           std::to_string(ifr.ifr_hwaddr.sa_family) + ", CAN is " +
                           std::to_string(ARPHRD_CAN) + ")"));
  }
  if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) != 0) fail(system_error("SIOCGIFFLAGS"));
  if ((ifr.ifr_flags & IFF_UP) == 0) {
    fail(SocketCanSetupError(ifname + ": the interface is down (`ip link set " + ifname +
                             " up type can bitrate ...`, or `ip link set " + ifname +
                             " up` for vcan)"));
  }
  if (::ioctl(fd_, SIOCGIFMTU, &ifr) != 0) fail(system_error("SIOCGIFMTU"));
  const int mtu = ifr.ifr_mtu;
  if (config.fd && mtu < static_cast<int>(CANFD_MTU)) {
    fail(SocketCanSetupError(ifname + ": the config asks for CAN FD, but the interface carries " +
                             "classic CAN only (MTU " + std::to_string(mtu) + ", CAN FD needs " +
                             std::to_string(CANFD_MTU) + "): `ip link set " + ifname +
                             " type can bitrate ... dbitrate ... fd on`, or the classic variant"));
  }

  const auto set = [&](int level, int option, const void* value, socklen_t size, const char* what) {
    if (::setsockopt(fd_, level, option, value, size) != 0) fail(system_error(what));
  };
  std::vector<can_filter> filters;
  filters.reserve(config.accept_ids.size());
  for (const std::uint32_t id : config.accept_ids) {
    // The mask takes the EFF and RTR bits too: a 29-bit frame or a remote request with the
    // same low bits is not ours.
    filters.push_back({.can_id = id, .can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  set(SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
      static_cast<socklen_t>(filters.size() * sizeof(can_filter)), "CAN_RAW_FILTER");
  const int off = 0;
  const int on = 1;
  set(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &off, sizeof off, "CAN_RAW_RECV_OWN_MSGS");
  if (config.fd) set(SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on, "CAN_RAW_FD_FRAMES");
  const can_err_mask_t error_mask = kErrorMask;
  set(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &error_mask, sizeof error_mask, "CAN_RAW_ERR_FILTER");
  set(SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "SO_TIMESTAMPNS");
  if (config.send_buffer_bytes > 0) {
    set(SOL_SOCKET, SO_SNDBUF, &config.send_buffer_bytes, sizeof config.send_buffer_bytes,
        "SO_SNDBUF");
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = ifindex;
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    fail(system_error("bind"));
  }
  std::snprintf(name_.data(), name_.size(), "socketcan:%s", ifname.c_str());
}

SocketCanLink::~SocketCanLink() {
  if (fd_ >= 0) ::close(fd_);
}

LinkStatus SocketCanLink::send(const CanFrame& frame) noexcept {
  const bool fits =
      frame.fd ? (fd_frames_ && frame.length <= CANFD_MAX_DLEN) : frame.length <= CAN_MAX_DLEN;
  if (!fits || frame.id > CAN_SFF_MASK || health_.bus_off) {
    ++health_.send_errors;
    return LinkStatus::kError;
  }
  canfd_frame out{};
  out.can_id = frame.id;
  out.len = frame.length;
  // FDF marks the FD frame for the kernel's newer paths; BRS: the data phase at the data rate.
  if (frame.fd) out.flags = CANFD_BRS | CANFD_FDF;
  std::memcpy(out.data, frame.data.data(), frame.length);
  const std::size_t size = frame.fd ? CANFD_MTU : CAN_MTU;
  // Errors: ENETDOWN (the interface went down), EINVAL (a frame above the interface's MTU).
  return count_send_result(::write(fd_, &out, size), size, health_);
}

void SocketCanLink::take_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept {
  ++health_.error_frames;
  if ((can_id & CAN_ERR_TX_TIMEOUT) != 0) ++health_.tx_timeouts;
  if ((can_id & CAN_ERR_CRTL) != 0) {
    // The kernel reports each state change with the new state's bits (can_change_state());
    // the overflow bits alone say nothing of the state.
    const std::uint8_t crtl = data[1];
    if ((crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
      health_.error_passive = true;
      health_.error_warning = true;  // passive (> 127) is past warning (> 96) too
    } else if ((crtl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
      health_.error_passive = false;
      health_.error_warning = true;
    } else if ((crtl & CAN_ERR_CRTL_ACTIVE) != 0) {
      health_.error_passive = false;
      health_.error_warning = false;
    }
  }
  if ((can_id & CAN_ERR_BUSOFF) != 0) health_.bus_off = true;
  if ((can_id & CAN_ERR_RESTARTED) != 0) {
    // A restarted controller starts error active with its counters at zero.
    ++health_.restarts;
    health_.bus_off = false;
    health_.error_passive = false;
    health_.error_warning = false;
  }
}

bool SocketCanLink::fill_pending() noexcept {
  if (has_pending_) return true;
  for (;;) {
    canfd_frame in{};
    iovec io{.iov_base = &in, .iov_len = sizeof in};
    alignas(cmsghdr) std::array<std::uint8_t, CMSG_SPACE(sizeof(timespec)) + 32> control{};
    msghdr message{};
    message.msg_iov = &io;
    message.msg_iovlen = 1;
    message.msg_control = control.data();
    message.msg_controllen = control.size();
    const ssize_t n = ::recvmsg(fd_, &message, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return false;
      if (errno == EINTR) continue;
      ++health_.receive_errors;  // ENETDOWN and the like: reported once by the kernel
      return false;
    }
    const bool classic = n == static_cast<ssize_t>(CAN_MTU);
    const bool fd = fd_frames_ && n == static_cast<ssize_t>(CANFD_MTU);
    if ((!classic && !fd) || (message.msg_flags & MSG_TRUNC) != 0) {
      ++health_.malformed;
      continue;
    }
    if ((in.can_id & CAN_ERR_FLAG) != 0) {
      take_error_frame(in.can_id, in.data);
      continue;
    }
    // The filter takes neither (its mask has both bits): defence, not a path.
    if ((in.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) != 0 ||
        in.len > (fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN)) {
      ++health_.malformed;
      continue;
    }
    // The kernel stamps the frame's arrival in CLOCK_REALTIME; the loop's clock is
    // CLOCK_MONOTONIC. The offset between the two is sampled now, at each read, rather than
    // once at open: a step or slew of the wall clock (NTP, an operator) since open then shifts
    // no timestamp; only one between the arrival and this read could, and the clamp below
    // keeps even that from making a frame younger than its read.
    const std::int64_t read_ns = monotonic_ns();
    std::int64_t rx_ns = read_ns;
    for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS &&
          c->cmsg_len >= CMSG_LEN(sizeof(timespec))) {
        timespec stamp{};
        std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
        timespec wall{};
        clock_gettime(CLOCK_REALTIME, &wall);
        const std::int64_t stamped_ns = ns_of(stamp) + (read_ns - ns_of(wall));
        if (stamped_ns < read_ns) rx_ns = stamped_ns;
      }
    }
    pending_.frame.id = in.can_id & CAN_SFF_MASK;
    pending_.frame.length = in.len;
    pending_.frame.fd = fd;
    pending_.frame.data = {};
    std::memcpy(pending_.frame.data.data(), in.data, in.len);
    pending_.rx_time_ns = rx_ns;
    has_pending_ = true;
    // A frame received: the controller is on the bus again (a bus-off controller receives
    // nothing), even if its restart's error frame was lost.
    health_.bus_off = false;
    return true;
  }
}

LinkStatus SocketCanLink::receive(ReceivedFrame& out) noexcept {
  if (!fill_pending()) return LinkStatus::kNoFrame;
  out = pending_;
  has_pending_ = false;
  ++health_.frames_received;
  return LinkStatus::kOk;
}

bool SocketCanLink::wait_for_frame(std::int64_t deadline_ns) noexcept {
  for (;;) {
    if (fill_pending()) return true;
    const std::int64_t left_ns = deadline_ns - monotonic_ns();
    if (left_ns <= 0) return false;
    pollfd p{.fd = fd_, .events = POLLIN, .revents = 0};
    const timespec timeout{.tv_sec = static_cast<time_t>(left_ns / kNsPerS),
                           .tv_nsec = static_cast<long>(left_ns % kNsPerS)};
    const int r = ::ppoll(&p, 1, &timeout, nullptr);
    if (r == 0) return fill_pending();
    if (r < 0 && errno != EINTR) return false;
  }
}

}  // namespace ambd::daemon::can
