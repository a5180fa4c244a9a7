#include "daemon/rig/cannelloni_format.hpp"

namespace ambd::daemon::can::cannelloni {
namespace {

// <linux/can.h> and <linux/can/netlink.h>'s bits, without the system header (the codec's
// frames carry none of them).
constexpr std::uint32_t kEffFlag = 0x80000000U;  // CAN_EFF_FLAG: 29-bit identifier
constexpr std::uint32_t kRtrFlag = 0x40000000U;  // CAN_RTR_FLAG: remote frame
constexpr std::uint32_t kErrFlag = 0x20000000U;  // CAN_ERR_FLAG: error frame
constexpr std::uint32_t kSffMask = 0x000007FFU;
constexpr std::uint8_t kFdLengthBit = 0x80;
constexpr std::uint8_t kFdBrs = 0x01;  // CANFD_BRS: bit-rate switch
constexpr std::uint8_t kFdFdf = 0x04;  // CANFD_FDF: an FD frame

}  // namespace

bool valid_length(bool fd, std::size_t length) noexcept {
  if (length <= 8) return true;
  if (!fd) return false;
  switch (length) {
    case 12:
    case 16:
    case 20:
    case 24:
    case 32:
    case 48:
    case 64:
      return true;
    default:
      return false;
  }
}

std::size_t encode(std::span<const CanFrame> frames, std::uint8_t seq,
                   std::span<std::uint8_t> out) noexcept {
  if (out.size() < kHeaderBytes || frames.size() > 0xFFFF) return 0;
  out[0] = kVersion;
  out[1] = kOpData;
  out[2] = seq;
  out[3] = static_cast<std::uint8_t>(frames.size() >> 8);
  out[4] = static_cast<std::uint8_t>(frames.size() & 0xFF);
  std::size_t n = kHeaderBytes;
  for (const CanFrame& f : frames) {
    if (f.id > kSffMask || !valid_length(f.fd, f.length)) return 0;
    const std::size_t need = 4 + 1 + (f.fd ? 1 : 0) + f.length;
    if (out.size() - n < need) return 0;
    out[n++] = 0;
    out[n++] = 0;
    out[n++] = static_cast<std::uint8_t>(f.id >> 8);
    out[n++] = static_cast<std::uint8_t>(f.id & 0xFF);
    out[n++] = static_cast<std::uint8_t>(f.length | (f.fd ? kFdLengthBit : 0));
    if (f.fd) out[n++] = static_cast<std::uint8_t>(kFdBrs | kFdFdf);
    for (std::size_t i = 0; i < f.length; ++i) out[n++] = f.data[i];
  }
  return n;
}

DatagramReader::DatagramReader(std::span<const std::uint8_t> datagram) noexcept : bytes_(datagram) {
  if (bytes_.size() < kHeaderBytes || bytes_[0] != kVersion || bytes_[1] != kOpData) {
    malformed_ = true;
    return;
  }
  seq_ = bytes_[2];
  remaining_ = (static_cast<std::size_t>(bytes_[3]) << 8) | bytes_[4];
}

ReadStatus DatagramReader::next(CanFrame& out) noexcept {
  if (malformed_) return ReadStatus::kMalformed;
  if (remaining_ == 0) {
    // Bytes past the counted frames: the count and the datagram disagree.
    if (offset_ != bytes_.size()) {
      malformed_ = true;
      return ReadStatus::kMalformed;
    }
    return ReadStatus::kEnd;
  }
  const auto fail = [this] {
    malformed_ = true;
    return ReadStatus::kMalformed;
  };
  if (bytes_.size() - offset_ < 5) return fail();
  std::uint32_t can_id = 0;
  for (int i = 0; i < 4; ++i) can_id = (can_id << 8) | bytes_[offset_++];
  const std::uint8_t len_byte = bytes_[offset_++];
  const bool fd = (len_byte & kFdLengthBit) != 0;
  const std::size_t length = len_byte & static_cast<std::uint8_t>(~kFdLengthBit);
  if (fd) {
    if (offset_ >= bytes_.size()) return fail();
    ++offset_;  // the FD flags (BRS, ESI): nothing the codec keeps
  }
  if (!valid_length(fd, length) || bytes_.size() - offset_ < length) return fail();
  --remaining_;
  const std::size_t payload = offset_;
  offset_ += length;
  if ((can_id & (kEffFlag | kRtrFlag | kErrFlag)) != 0 || (can_id & ~kSffMask) != 0) {
    return ReadStatus::kForeign;
  }
  out.id = can_id;
  out.fd = fd;
  out.length = static_cast<std::uint8_t>(length);
  out.data = {};
  for (std::size_t i = 0; i < length; ++i) out.data[i] = bytes_[payload + i];
  return ReadStatus::kFrame;
}

}  // namespace ambd::daemon::can::cannelloni
