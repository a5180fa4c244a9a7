// The UDP tunnel against a plain socket speaking cannelloni's format on loopback: what the
// far end (cannelloni, amb-rig-sim) sees of our frames, and what we make of theirs, bad ones
// included.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <vector>

#include "daemon/rig/cannelloni_format.hpp"
#include "daemon/rig/monotonic_clock.hpp"
#include "daemon/rig/udp_can_link.hpp"
#include "tests/loopback_udp_peer.hpp"

namespace ambd::daemon::can {
namespace {

std::int64_t now_ns() {
  const timespec t = monotonic_now();
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

using Peer = ambd::test::LoopbackUdpPeer;

CanFrame frame(std::uint32_t id, std::uint8_t length, bool fd, std::uint8_t first) {
  CanFrame f;
  f.id = id;
  f.length = length;
  f.fd = fd;
  for (std::size_t i = 0; i < length; ++i) f.data[i] = static_cast<std::uint8_t>(first + i);
  return f;
}

std::vector<std::uint8_t> datagram(const std::vector<CanFrame>& frames, std::uint8_t seq = 0) {
  std::vector<std::uint8_t> out(4096);
  out.resize(cannelloni::encode(frames, seq, out));
  return out;
}

TEST(UdpCanLink, SendsOneCannelloniDatagramPerFrameWithAdvancingSequence) {
  Peer peer;
  UdpCanLink link({.local = {.host = "127.0.0.1", .port = 0},
                   .peer = {.host = "127.0.0.1", .port = peer.port}});
  ASSERT_EQ(link.send(frame(0x101, 8, false, 1)), LinkStatus::kOk);
  ASSERT_EQ(link.send(frame(0x102, 64, true, 9)), LinkStatus::kOk);
  const auto a = peer.receive();
  const auto b = peer.receive();
  // cannelloni v2 by hand, not through our encoder: header, can_id big endian, len, payload.
  ASSERT_EQ(a.size(), 5U + 4 + 1 + 8);
  EXPECT_EQ(a[0], 2);  // version
  EXPECT_EQ(a[1], 0);  // op code: data
  EXPECT_EQ(a[2], 0);  // seq
  EXPECT_EQ(a[3], 0);
  EXPECT_EQ(a[4], 1);  // count
  EXPECT_EQ(a[7], 0x01);
  EXPECT_EQ(a[8], 0x01);
  EXPECT_EQ(a[9], 8);
  EXPECT_EQ(a[10], 1);
  EXPECT_EQ(a[17], 8);
  ASSERT_EQ(b.size(), 5U + 4 + 1 + 1 + 64);
  EXPECT_EQ(b[2], 1);          // seq advanced
  EXPECT_EQ(b[9], 0x80 | 64);  // FD: len | 0x80
  EXPECT_EQ(b[10], 0x05);      // BRS | FDF
  EXPECT_EQ(b[11], 9);
  EXPECT_EQ(link.health().frames_sent, 2U);
}

TEST(UdpCanLink, ReadsEveryFrameOfAnAggregatedDatagramInOrder) {
  Peer peer;
  UdpCanLink link({.local = {.host = "127.0.0.1", .port = 0},
                   .peer = {.host = "127.0.0.1", .port = peer.port}});
  ReceivedFrame got;
  EXPECT_EQ(link.receive(got), LinkStatus::kNoFrame);
  const std::int64_t sent_ns = now_ns();
  peer.send_to(link.local_port(), datagram({frame(0x10, 8, false, 0), frame(0x11, 0, false, 0),
                                            frame(0x12, 24, true, 40)}));
  ASSERT_TRUE(link.wait_for_frame(now_ns() + 2'000'000'000));
  std::vector<CanFrame> frames;
  while (link.receive(got) == LinkStatus::kOk) frames.push_back(got.frame);
  ASSERT_EQ(frames.size(), 3U);
  EXPECT_EQ(frames[0].id, 0x10U);
  EXPECT_EQ(frames[0].data[7], 7);
  EXPECT_EQ(frames[1].length, 0);
  EXPECT_TRUE(frames[2].fd);
  EXPECT_EQ(frames[2].length, 24);
  EXPECT_EQ(frames[2].data[23], 63);
  EXPECT_GE(got.rx_time_ns, sent_ns);  // stamped when it was read, not later per frame
  EXPECT_LE(got.rx_time_ns, now_ns());
  EXPECT_EQ(link.health().frames_received, 3U);
  EXPECT_FALSE(link.wait_for_frame(now_ns()));  // nothing left: the deadline has passed
}

TEST(UdpCanLink, CountsAndSurvivesMalformedDatagramsAndForeignFrames) {
  Peer peer;
  UdpCanLink link({.local = {.host = "127.0.0.1", .port = 0},
                   .peer = {.host = "127.0.0.1", .port = peer.port}});
  auto truncated = datagram({frame(0x10, 8, false, 0)});
  truncated.pop_back();
  peer.send_to(link.local_port(), truncated);
  peer.send_to(link.local_port(), {1, 0, 0, 0, 0});  // version 1
  auto extended = datagram({frame(0x10, 8, false, 0), frame(0x20, 1, false, 5)});
  extended[5] |= 0x80;  // CAN_EFF_FLAG on the first frame: a 29-bit frame, not ours
  peer.send_to(link.local_port(), extended);
  auto bad_length = datagram({frame(0x10, 8, false, 0)});
  bad_length[9] = 9;  // classic frames carry at most 8 bytes
  bad_length.push_back(0);
  peer.send_to(link.local_port(), bad_length);
  ASSERT_TRUE(link.wait_for_frame(now_ns() + 2'000'000'000));
  ::usleep(20'000);  // all four datagrams have arrived on loopback
  ReceivedFrame got;
  std::vector<CanFrame> frames;
  while (link.receive(got) == LinkStatus::kOk) frames.push_back(got.frame);
  ASSERT_EQ(frames.size(), 1U);  // the second frame of the datagram with the foreign one
  EXPECT_EQ(frames[0].id, 0x20U);
  EXPECT_EQ(link.health().malformed, 4U);  // truncated, version, foreign, length
}

TEST(UdpCanLink, TakesFramesOnlyFromItsPeer) {
  Peer peer;
  Peer stranger;
  UdpCanLink link({.local = {.host = "127.0.0.1", .port = 0},
                   .peer = {.host = "127.0.0.1", .port = peer.port}});
  stranger.send_to(link.local_port(), datagram({frame(0x10, 8, false, 0)}));
  peer.send_to(link.local_port(), datagram({frame(0x11, 8, false, 0)}));
  ASSERT_TRUE(link.wait_for_frame(now_ns() + 2'000'000'000));
  ::usleep(20'000);
  ReceivedFrame got;
  ASSERT_EQ(link.receive(got), LinkStatus::kOk);
  EXPECT_EQ(got.frame.id, 0x11U);
  EXPECT_EQ(link.receive(got), LinkStatus::kNoFrame);
}

TEST(UdpCanLink, WaitReturnsByItsDeadline) {
  Peer peer;
  UdpCanLink link({.local = {.host = "127.0.0.1", .port = 0},
                   .peer = {.host = "127.0.0.1", .port = peer.port}});
  const std::int64_t start = now_ns();
  EXPECT_FALSE(link.wait_for_frame(start + 5'000'000));
  EXPECT_GE(now_ns() - start, 5'000'000);
}

TEST(UdpCanLink, RefusesABadAddressAtStartWithTheReason) {
  try {
    UdpCanLink link(
        {.local = {.host = "localhost", .port = 0}, .peer = {.host = "127.0.0.1", .port = 1}});
    FAIL() << "a host name was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("\"localhost\" is not a numeric IPv4 address"),
              std::string::npos);
  }
  Peer peer;
  UdpCanLink first({.local = {.host = "127.0.0.1", .port = 0},
                    .peer = {.host = "127.0.0.1", .port = peer.port}});
  try {
    UdpCanLink second({.local = {.host = "127.0.0.1", .port = first.local_port()},
                       .peer = {.host = "127.0.0.1", .port = peer.port}});
    FAIL() << "a port in use was bound";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bind 127.0.0.1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("in use"), std::string::npos) << e.what();
  }
}

TEST(CannelloniFormat, RefusesWhatTheProtocolDoesNotCarry) {
  std::array<std::uint8_t, 256> out{};
  EXPECT_EQ(cannelloni::encode(std::vector<CanFrame>{frame(0x800, 8, false, 0)}, 0, out), 0U);
  EXPECT_EQ(cannelloni::encode(std::vector<CanFrame>{frame(0x10, 9, false, 0)}, 0, out), 0U);
  EXPECT_EQ(cannelloni::encode(std::vector<CanFrame>{frame(0x10, 13, true, 0)}, 0, out), 0U);
  EXPECT_EQ(cannelloni::encode(std::vector<CanFrame>{frame(0x10, 64, true, 0)}, 0,
                               std::span<std::uint8_t>(out.data(), 40)),
            0U);
  EXPECT_EQ(cannelloni::encode(std::vector<CanFrame>{frame(0x10, 12, true, 0)}, 0, out),
            5U + 6 + 12);
}

}  // namespace
}  // namespace ambd::daemon::can
