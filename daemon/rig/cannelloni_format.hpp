#pragma once
// The UDP tunnel's datagram format: cannelloni's (github.com/mguentner/cannelloni,
// doc/udp_format.md, version 2), so that the tunnel's far end can be cannelloni itself,
// bridging to a real CAN bus on another machine, as well as amb-rig-sim or a test. A datagram
// is a 5-byte header (version 2, op code 0 = data, a sequence number, the frame count, big
// endian) and that many frames: can_id (4 bytes, big endian, <linux/can.h>'s flags in the top
// bits), len (a CAN FD frame has 0x80 set and a flags byte after it), the payload.
// Real-time safe: no allocation, no exceptions.
#include <cstddef>
#include <cstdint>
#include <span>

#include "daemon/rig/can_frame.hpp"

namespace ambd::daemon::can::cannelloni {

inline constexpr std::uint8_t kVersion = 2;
inline constexpr std::uint8_t kOpData = 0;
inline constexpr std::size_t kHeaderBytes = 5;
/// The largest frame's encoding: can_id, len, flags, 64 bytes.
inline constexpr std::size_t kMaxFrameBytes = 4 + 1 + 1 + kMaxFramePayload;

/// Writes a datagram of frames with sequence number seq into out; returns its length, or 0 when
/// out is too short or a frame is not one the protocol carries (an identifier past 11 bits, a
/// length its kind cannot have).
[[nodiscard]] std::size_t encode(std::span<const CanFrame> frames, std::uint8_t seq,
                                 std::span<std::uint8_t> out) noexcept;

/// A CAN FD payload length (0..8, 12, 16, 20, 24, 32, 48, 64); a classic frame's is 0..8.
[[nodiscard]] bool valid_length(bool fd, std::size_t length) noexcept;

enum class ReadStatus : std::uint8_t {
  kFrame,      ///< a frame was read
  kEnd,        ///< the datagram has no more frames
  kMalformed,  ///< a bad header, a truncated frame, a bad length: the rest is dropped
  kForeign,    ///< a frame we do not carry (29-bit, remote or error frame): skipped
};

/// Reads one datagram's frames in turn; the bytes must outlive the reader.
class DatagramReader {
 public:
  /// kMalformed from the first next() if the header is not a version-2 data header or its
  /// count is not what follows.
  explicit DatagramReader(std::span<const std::uint8_t> datagram) noexcept;
  ReadStatus next(CanFrame& out) noexcept;
  [[nodiscard]] std::uint8_t sequence() const noexcept { return seq_; }
  /// No frame is left to read (or the datagram was malformed).
  [[nodiscard]] bool done() const noexcept { return malformed_ || remaining_ == 0; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t offset_ = kHeaderBytes;
  std::size_t remaining_ = 0;
  std::uint8_t seq_ = 0;
  bool malformed_ = false;
};

}  // namespace ambd::daemon::can::cannelloni
