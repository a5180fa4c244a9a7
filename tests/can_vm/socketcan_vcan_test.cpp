// SocketCanLink against a real kernel CAN stack: run inside the qemu guest of run_vcan.sh
// (Debian's kernel, can + can-raw + vcan + sch_plug loaded), never on the host. Interfaces
// (run_vcan.sh makes them): vcan0 and vcan2..3 with MTU 72 (CAN FD), vcan1 with MTU 16
// (classic only). Each test takes its own interface or its own identifiers, so no test sees
// another's frames. Correctness only: the emulated CPU's timings are nobody's.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/netlink.h>
#include <linux/pkt_sched.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "daemon/rig/monotonic_clock.hpp"
#include "daemon/rig/socketcan_link.hpp"

namespace ambd::daemon::can {
namespace {

std::int64_t now_ns() {
  const timespec t = monotonic_now();
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}
constexpr std::int64_t kMs = 1'000'000;
// How long a test waits for a frame that must come: generous, the guest is emulated.
constexpr std::int64_t kPatience = 10'000 * kMs;

CanFrame frame(std::uint32_t id, std::uint8_t length, bool fd, std::uint8_t first) {
  CanFrame f;
  f.id = id;
  f.length = length;
  f.fd = fd;
  for (std::uint8_t i = 0; i < length; ++i) f.data[i] = static_cast<std::uint8_t>(first + i);
  return f;
}

SocketCanConfig config(const char* interface, bool fd, std::vector<std::uint32_t> ids) {
  SocketCanConfig c;
  c.interface = interface;
  c.fd = fd;
  c.accept_ids = std::move(ids);
  return c;
}

// The next frame the link takes within kPatience; fails the test if none.
ReceivedFrame next_frame(SocketCanLink& link) {
  ReceivedFrame r;
  EXPECT_TRUE(link.wait_for_frame(now_ns() + kPatience)) << link.name() << ": no frame";
  EXPECT_EQ(link.receive(r), LinkStatus::kOk) << link.name();
  return r;
}

// A plain raw CAN socket: the other side, as candump/cansend would be.
struct RawSocket {
  int fd = -1;
  explicit RawSocket(const char* interface, bool fd_frames = true) {
    fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    EXPECT_GE(fd, 0) << std::strerror(errno);
    const int on = 1;
    if (fd_frames) ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on);
    sockaddr_can a{};
    a.can_family = AF_CAN;
    a.can_ifindex = static_cast<int>(if_nametoindex(interface));
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << std::strerror(errno);
  }
  ~RawSocket() { ::close(fd); }
  RawSocket(const RawSocket&) = delete;
  RawSocket& operator=(const RawSocket&) = delete;
  // The raw write's errno (0: sent).
  int send(std::uint32_t can_id, std::vector<std::uint8_t> data, bool fd_frame = false) const {
    canfd_frame f{};
    f.can_id = can_id;
    f.len = static_cast<std::uint8_t>(data.size());
    if (fd_frame) f.flags = CANFD_BRS | CANFD_FDF;
    std::memcpy(f.data, data.data(), data.size());
    const std::size_t size = fd_frame ? CANFD_MTU : CAN_MTU;
    return ::write(fd, &f, size) == static_cast<ssize_t>(size) ? 0 : errno;
  }
  // The next frame within kPatience (false if none).
  bool receive(canfd_frame& f, int timeout_ms = 10'000) const {
    pollfd p{.fd = fd, .events = POLLIN, .revents = 0};
    if (::poll(&p, 1, timeout_ms) != 1) return false;
    return ::read(fd, &f, sizeof f) > 0;
  }
};

// An error frame as a controller's driver sends it (can_frame with CAN_ERR_FLAG, the class
// bits in can_id, the details in data): a raw socket may write one, and vcan delivers it to
// every socket whose CAN_RAW_ERR_FILTER takes its class.
void inject_error(const RawSocket& raw, std::uint32_t error_class, std::uint8_t crtl = 0) {
  std::vector<std::uint8_t> data(CAN_ERR_DLC, 0);
  data[1] = crtl;
  ASSERT_EQ(raw.send(CAN_ERR_FLAG | error_class, data), 0);
}

// ioctl on an interface: its flags up/down, its MTU.
void set_interface(const char* interface, bool up, int mtu = 0) {
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface, IFNAMSIZ - 1);
  ASSERT_EQ(::ioctl(s, SIOCGIFFLAGS, &ifr), 0);
  ifr.ifr_flags = static_cast<short>(up ? (ifr.ifr_flags | IFF_UP) : (ifr.ifr_flags & ~IFF_UP));
  ASSERT_EQ(::ioctl(s, SIOCSIFFLAGS, &ifr), 0) << std::strerror(errno);
  if (mtu > 0) {
    ifr.ifr_mtu = mtu;
    ASSERT_EQ(::ioctl(s, SIOCSIFMTU, &ifr), 0) << std::strerror(errno);
  }
  ::close(s);
}

// The plug qdisc (sch_plug) as the interface's root: it holds every frame written until told
// to release them, so the frames stay charged to the writing socket (its send buffer fills:
// EAGAIN) and beyond its limit [bytes] the qdisc drops (ENOBUFS). vcan has no queue of its
// own, so this is how a bus that does not keep up looks to a writer. One netlink request:
// RTM_NEWQDISC (create, or change to release) or RTM_DELQDISC.
void plug_qdisc(const char* interface, std::uint16_t type, std::uint16_t flags, int action,
                std::uint32_t limit_bytes) {
  const int nl = ::socket(AF_NETLINK, SOCK_RAW, NETLINK_ROUTE);
  ASSERT_GE(nl, 0);
  struct {
    nlmsghdr header;
    tcmsg tc;
    std::uint8_t attributes[128];
  } request{};
  request.header.nlmsg_len = NLMSG_LENGTH(sizeof(tcmsg));
  request.header.nlmsg_type = type;
  request.header.nlmsg_flags = static_cast<std::uint16_t>(NLM_F_REQUEST | NLM_F_ACK | flags);
  request.tc.tcm_family = AF_UNSPEC;
  request.tc.tcm_ifindex = static_cast<int>(if_nametoindex(interface));
  request.tc.tcm_handle = 0x10000;  // 1:
  request.tc.tcm_parent = TC_H_ROOT;
  const auto add = [&](std::uint16_t attribute, const void* data, std::size_t size) {
    auto* a = reinterpret_cast<rtattr*>(reinterpret_cast<std::uint8_t*>(&request) +
                                        NLMSG_ALIGN(request.header.nlmsg_len));
    a->rta_type = attribute;
    a->rta_len = static_cast<std::uint16_t>(RTA_LENGTH(size));
    std::memcpy(RTA_DATA(a), data, size);
    request.header.nlmsg_len = NLMSG_ALIGN(request.header.nlmsg_len) + RTA_ALIGN(a->rta_len);
  };
  add(TCA_KIND, "plug", 5);
  if (type == RTM_NEWQDISC) {
    const tc_plug_qopt options{.action = action, .limit = limit_bytes};
    add(TCA_OPTIONS, &options, sizeof options);
  }
  ASSERT_EQ(::send(nl, &request, request.header.nlmsg_len, 0),
            static_cast<ssize_t>(request.header.nlmsg_len));
  alignas(nlmsghdr) std::uint8_t reply[1024];
  const ssize_t n = ::recv(nl, reply, sizeof reply, 0);
  ASSERT_GT(n, 0);
  const auto* h = reinterpret_cast<const nlmsghdr*>(reply);
  ASSERT_EQ(h->nlmsg_type, NLMSG_ERROR);
  const auto* e = reinterpret_cast<const nlmsgerr*>(NLMSG_DATA(h));
  ASSERT_EQ(e->error, 0) << "qdisc request: " << std::strerror(-e->error);
  ::close(nl);
}

TEST(SocketCanVcan, FramesBothWaysWithKernelTimestamps) {
  // The CAN rig's end and the rig's end of one bus, each taking the other's frames.
  SocketCanLink ambd(config("vcan0", false, frames_sent_by(Node::kRig, Variant::kClassic)));
  SocketCanLink rig(config("vcan0", false, frames_sent_by(Node::kAmbd, Variant::kClassic)));
  EXPECT_STREQ(ambd.name(), "socketcan:vcan0");

  const std::int64_t before_ns = now_ns();
  ASSERT_EQ(ambd.send(frame(0x100, 8, false, 10)), LinkStatus::kOk);
  // The frame waits in the socket while we sleep: its kernel timestamp is its arrival, before
  // the read (the read time would be after the sleep).
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::int64_t read_ns = now_ns();
  const ReceivedFrame at_rig = next_frame(rig);
  EXPECT_EQ(at_rig.frame.id, 0x100u);
  EXPECT_EQ(at_rig.frame.length, 8);
  EXPECT_FALSE(at_rig.frame.fd);
  EXPECT_EQ(at_rig.frame.data[0], 10);
  EXPECT_EQ(at_rig.frame.data[7], 17);
  EXPECT_GE(at_rig.rx_time_ns, before_ns);
  EXPECT_LT(at_rig.rx_time_ns, read_ns);

  ASSERT_EQ(rig.send(frame(0x110, 6, false, 40)), LinkStatus::kOk);
  const ReceivedFrame at_ambd = next_frame(ambd);
  EXPECT_EQ(at_ambd.frame.id, 0x110u);
  EXPECT_EQ(at_ambd.frame.length, 6);
  EXPECT_EQ(at_ambd.frame.data[5], 45);
  EXPECT_GE(at_ambd.rx_time_ns, before_ns);
  EXPECT_LE(at_ambd.rx_time_ns, now_ns());

  // Neither end got its own frame back (CAN_RAW_RECV_OWN_MSGS off), and each counted.
  ReceivedFrame none;
  EXPECT_EQ(ambd.receive(none), LinkStatus::kNoFrame);
  EXPECT_EQ(rig.receive(none), LinkStatus::kNoFrame);
  EXPECT_EQ(ambd.health().frames_sent, 1u);
  EXPECT_EQ(ambd.health().frames_received, 1u);
  EXPECT_EQ(rig.health().frames_received, 1u);
}

TEST(SocketCanVcan, OwnFramesDoNotComeBackEvenWhenTheFilterTakesThem) {
  SocketCanLink link(config("vcan0", false, {0x130}));
  RawSocket listener("vcan0");
  ASSERT_EQ(link.send(frame(0x130, 2, false, 1)), LinkStatus::kOk);
  canfd_frame seen{};
  ASSERT_TRUE(listener.receive(seen));  // it is on the bus
  EXPECT_EQ(seen.can_id, 0x130u);
  EXPECT_FALSE(link.wait_for_frame(now_ns() + 200 * kMs));
}

TEST(SocketCanVcan, CanFdFramesBothWays) {
  SocketCanLink ambd(config("vcan2", true, frames_sent_by(Node::kRig, Variant::kFd)));
  SocketCanLink rig(config("vcan2", true, frames_sent_by(Node::kAmbd, Variant::kFd)));
  ASSERT_EQ(rig.send(frame(0x210, 24, true, 100)), LinkStatus::kOk);
  const ReceivedFrame sample = next_frame(ambd);
  EXPECT_EQ(sample.frame.id, 0x210u);
  EXPECT_TRUE(sample.frame.fd);
  EXPECT_EQ(sample.frame.length, 24);
  EXPECT_EQ(sample.frame.data[23], 123);

  ASSERT_EQ(ambd.send(frame(0x200, 16, true, 7)), LinkStatus::kOk);
  const ReceivedFrame command = next_frame(rig);
  EXPECT_EQ(command.frame.id, 0x200u);
  EXPECT_TRUE(command.frame.fd);
  EXPECT_EQ(command.frame.length, 16);
  EXPECT_EQ(command.frame.data[15], 22);

  // The FD bus carries the raw socket's 64-byte frame and classic frames too.
  RawSocket raw("vcan2");
  std::vector<std::uint8_t> big(64);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<std::uint8_t>(200 - i);
  ASSERT_EQ(raw.send(0x280, big, true), 0);
  ASSERT_EQ(raw.send(0x090, {1, 2, 3}), 0);
  const ReceivedFrame status = next_frame(ambd);
  EXPECT_EQ(status.frame.id, 0x280u);
  EXPECT_EQ(status.frame.length, 64);
  EXPECT_EQ(status.frame.data[63], 137);
  const ReceivedFrame classic = next_frame(ambd);
  EXPECT_EQ(classic.frame.id, 0x090u);
  EXPECT_FALSE(classic.frame.fd);
  EXPECT_EQ(classic.frame.length, 3);
}

TEST(SocketCanVcan, AClassicLinkTakesNoFdFrames) {
  SocketCanLink classic(config("vcan2", false, {0x210}));
  RawSocket raw("vcan2");
  ASSERT_EQ(raw.send(0x210, std::vector<std::uint8_t>(24, 5), true),
            0);  // not for a classic socket
  ASSERT_EQ(raw.send(0x210, {9}), 0);
  const ReceivedFrame r = next_frame(classic);
  EXPECT_FALSE(r.frame.fd);
  EXPECT_EQ(r.frame.length, 1);
  EXPECT_EQ(r.frame.data[0], 9);
  // An FD frame from a classic link is refused before the kernel: the variant cannot carry it.
  EXPECT_EQ(classic.send(frame(0x200, 16, true, 0)), LinkStatus::kError);
  EXPECT_EQ(classic.send(frame(0x100, 12, false, 0)), LinkStatus::kError);
  EXPECT_EQ(classic.health().send_errors, 2u);
}

TEST(SocketCanVcan, TheKernelFilterPassesOnlyOurIdentifiers) {
  SocketCanLink link(config("vcan0", false, {0x110, 0x112}));
  RawSocket raw("vcan0");
  // Sent first, so that any of them that passed would arrive before the one that must.
  ASSERT_EQ(raw.send(0x111, {1}), 0);                 // another identifier
  ASSERT_EQ(raw.send(0x110 | CAN_EFF_FLAG, {2}), 0);  // same low bits, 29-bit
  ASSERT_EQ(raw.send(0x110 | CAN_RTR_FLAG, {}), 0);   // a remote request
  ASSERT_EQ(raw.send(0x100, {4}), 0);                 // ambd's own command id
  ASSERT_EQ(raw.send(0x112, {5}), 0);
  const ReceivedFrame r = next_frame(link);
  EXPECT_EQ(r.frame.id, 0x112u);
  EXPECT_EQ(r.frame.data[0], 5);
  EXPECT_FALSE(link.wait_for_frame(now_ns() + 200 * kMs));
  EXPECT_EQ(link.health().frames_received, 1u);
  EXPECT_EQ(link.health().malformed, 0u);  // the kernel dropped them, not the link
}

TEST(SocketCanVcan, AnEmptyFilterTakesNothing) {
  SocketCanLink link(config("vcan0", false, {}));
  RawSocket raw("vcan0");
  ASSERT_EQ(raw.send(0x110, {1}), 0);
  EXPECT_FALSE(link.wait_for_frame(now_ns() + 200 * kMs));
}

TEST(SocketCanVcan, StartUpErrorsNameTheInterface) {
  try {
    SocketCanLink link(config("vcan1", true, {}));
    FAIL() << "an FD link opened on a classic interface";
  } catch (const SocketCanSetupError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("vcan1: the config asks for CAN FD", 0), 0u) << what;
    EXPECT_NE(what.find("MTU 16"), std::string::npos) << what;
  }
  try {
    SocketCanLink link(config("can7", false, {}));
    FAIL() << "opened a missing interface";
  } catch (const CanInterfaceError& e) {
    EXPECT_STREQ(e.what(), "can7: no such CAN interface");
  }
  try {
    SocketCanLink link(config("lo", false, {}));
    FAIL() << "opened the loopback interface as CAN";
  } catch (const CanInterfaceError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("lo: not a CAN interface", 0), 0u) << e.what();
  }
  // A classic link on the classic interface is fine.
  SocketCanLink classic(config("vcan1", false, {0x110}));
  EXPECT_EQ(classic.send(frame(0x100, 8, false, 0)), LinkStatus::kOk);
}

TEST(SocketCanVcan, AFrameAboveTheInterfacesMtuIsAnError) {
  // Opened FD-capable, then the interface is made classic under the link (down, MTU 16, up):
  // the kernel refuses the 72-byte write (EINVAL), the link counts a send error and goes on.
  SocketCanLink link(config("vcan3", true, {}));
  set_interface("vcan3", false, CAN_MTU);
  set_interface("vcan3", true);
  ReceivedFrame none;
  (void)link.receive(none);  // takes the socket's ENETDOWN of the down, if any
  const std::uint64_t errors_before = link.health().send_errors;
  EXPECT_EQ(link.send(frame(0x200, 16, true, 0)), LinkStatus::kError);
  EXPECT_EQ(link.health().send_errors, errors_before + 1);
  EXPECT_EQ(link.send(frame(0x100, 8, false, 0)), LinkStatus::kOk);  // classic still goes
  set_interface("vcan3", false, CANFD_MTU);
  set_interface("vcan3", true);
}

TEST(SocketCanVcan, AFullSendBufferIsBusyNeverBlocking) {
  // The plug qdisc holds every frame: they stay charged to the link's small send buffer.
  plug_qdisc("vcan0", RTM_NEWQDISC, NLM_F_CREATE | NLM_F_EXCL, TCQ_PLUG_BUFFER, 1u << 20);
  SocketCanConfig c = config("vcan0", false, {});
  c.send_buffer_bytes = 1;  // the kernel's minimum
  SocketCanLink link(c);
  int sent = 0;
  int busy = 0;
  for (int i = 0; i < 1000 && busy < 5; ++i) {
    const LinkStatus s = link.send(frame(0x100, 8, false, 0));
    sent += s == LinkStatus::kOk ? 1 : 0;
    busy += s == LinkStatus::kBusy ? 1 : 0;
    ASSERT_NE(s, LinkStatus::kError);
  }
  EXPECT_GT(sent, 0);
  EXPECT_EQ(busy, 5);
  EXPECT_EQ(link.health().send_busy, 5u);
  EXPECT_EQ(link.health().frames_sent, static_cast<std::uint64_t>(sent));
  std::printf("send buffer full after %d frames (EAGAIN)\n", sent);
  // Released, the queue drains and the link sends again.
  plug_qdisc("vcan0", RTM_NEWQDISC, 0, TCQ_PLUG_RELEASE_INDEFINITE, 1u << 20);
  bool resumed = false;
  for (int i = 0; i < 1000 && !resumed; ++i) {
    resumed = link.send(frame(0x100, 8, false, 0)) == LinkStatus::kOk;
    if (!resumed) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(resumed);
  plug_qdisc("vcan0", RTM_DELQDISC, 0, 0, 0);
}

TEST(SocketCanVcan, AQueueThatDropsIsBusyToo) {
  // A plug qdisc of 3 classic frames' room: the 4th is dropped, the write gives ENOBUFS.
  plug_qdisc("vcan0", RTM_NEWQDISC, NLM_F_CREATE | NLM_F_EXCL, TCQ_PLUG_BUFFER, 3 * CAN_MTU);
  {
    RawSocket raw("vcan0", false);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(raw.send(0x100, {1}), 0);
    EXPECT_EQ(raw.send(0x100, {1}), ENOBUFS);  // what the kernel says to a plain writer
  }
  plug_qdisc("vcan0", RTM_DELQDISC, 0, 0, 0);
  plug_qdisc("vcan0", RTM_NEWQDISC, NLM_F_CREATE | NLM_F_EXCL, TCQ_PLUG_BUFFER, 3 * CAN_MTU);
  SocketCanLink link(config("vcan0", false, {}));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(link.send(frame(0x100, 8, false, 0)), LinkStatus::kOk);
  EXPECT_EQ(link.send(frame(0x100, 8, false, 0)), LinkStatus::kBusy);
  EXPECT_EQ(link.health().send_busy, 1u);
  EXPECT_EQ(link.health().send_errors, 0u);
  plug_qdisc("vcan0", RTM_DELQDISC, 0, 0, 0);
}

TEST(SocketCanVcan, ErrorFramesBecomeHealth) {
  SocketCanLink link(config("vcan0", false, {0x110}));
  RawSocket controller("vcan0");  // plays the controller's driver
  const auto settle = [&] {
    // Error frames wake the wait but are no data frame: it runs to its deadline.
    EXPECT_FALSE(link.wait_for_frame(now_ns() + 100 * kMs));
  };
  inject_error(controller, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING);
  settle();
  EXPECT_TRUE(link.health().error_warning);
  EXPECT_FALSE(link.health().error_passive);
  inject_error(controller, CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE);
  settle();
  EXPECT_TRUE(link.health().error_passive);
  inject_error(controller, CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE);
  settle();
  EXPECT_FALSE(link.health().error_passive);
  EXPECT_FALSE(link.health().error_warning);
  inject_error(controller, CAN_ERR_TX_TIMEOUT);
  settle();
  EXPECT_EQ(link.health().tx_timeouts, 1u);
  // A class not subscribed (arbitration lost) never reaches the link.
  inject_error(controller, CAN_ERR_LOSTARB);
  settle();
  EXPECT_EQ(link.health().error_frames, 4u);

  inject_error(controller, CAN_ERR_BUSOFF);
  settle();
  EXPECT_TRUE(link.health().bus_off);
  EXPECT_EQ(link.send(frame(0x100, 8, false, 0)), LinkStatus::kError);  // the link is down
  inject_error(controller, CAN_ERR_RESTARTED);
  settle();
  EXPECT_FALSE(link.health().bus_off);
  EXPECT_EQ(link.health().restarts, 1u);
  EXPECT_EQ(link.send(frame(0x100, 8, false, 0)), LinkStatus::kOk);

  // Bus-off again, and a data frame arrives: the controller is on the bus again.
  inject_error(controller, CAN_ERR_BUSOFF);
  settle();
  ASSERT_TRUE(link.health().bus_off);
  ASSERT_EQ(controller.send(0x110, {3}), 0);
  (void)next_frame(link);
  EXPECT_FALSE(link.health().bus_off);
  EXPECT_EQ(link.health().error_frames, 7u);
  EXPECT_EQ(link.health().frames_received, 1u);
}

TEST(SocketCanVcan, WaitForFrameKeepsItsDeadline) {
  SocketCanLink link(config("vcan0", false, {0x112}));
  const std::int64_t deadline_ns = now_ns() + 100 * kMs;
  EXPECT_FALSE(link.wait_for_frame(deadline_ns));
  EXPECT_GE(now_ns(), deadline_ns);                   // not before it
  EXPECT_FALSE(link.wait_for_frame(now_ns() - kMs));  // a deadline past: no wait at all

  // A frame sent from another thread while the loop waits wakes it before its deadline.
  RawSocket raw("vcan0");
  std::thread sender([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_EQ(raw.send(0x112, {42}), 0);
  });
  const std::int64_t far_ns = now_ns() + 60'000 * kMs;
  EXPECT_TRUE(link.wait_for_frame(far_ns));
  EXPECT_LT(now_ns(), far_ns);
  sender.join();
  ReceivedFrame r;
  ASSERT_EQ(link.receive(r), LinkStatus::kOk);
  EXPECT_EQ(r.frame.data[0], 42);
  EXPECT_TRUE(link.wait_for_frame(now_ns()) == false);
}

}  // namespace
}  // namespace ambd::daemon::can
