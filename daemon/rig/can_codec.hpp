#pragma once
// The rig protocol's codec (docs/rig-protocol.md): a frame's signals to and from SI field
// values, with the layout and scaling of config/rig.dbc (the generated daemon/rig/rig_dbc.hpp),
// and its CRC and sequence counter. Real-time safe: no allocation, no exceptions.
#include <cstdint>
#include <span>

#include "daemon/rig/can_frame.hpp"
#include "daemon/rig/can_spec.hpp"

namespace ambd::daemon::can {

/// Every frame of the protocol, both variants, in the DBC's order.
[[nodiscard]] std::span<const FrameLayout> all_layouts() noexcept;
/// The layout of identifier id on a bus of this variant; nullptr for a frame not ours.
[[nodiscard]] const FrameLayout* find_layout(Variant variant, std::uint32_t id) noexcept;

/// The raw bits of a signal (sign-extended for a signed one).
[[nodiscard]] std::int64_t read_raw(const CanFrame& frame, const SignalSpec& signal) noexcept;
void write_raw(CanFrame& frame, const SignalSpec& signal, std::int64_t raw) noexcept;

/// The SI value of raw, and the raw of an SI value: to_raw is false when the value is not finite or
/// lies outside the signal's range by more than one step (within one step it is clamped to the
/// range: the quantisation of a value at its range's edge).
[[nodiscard]] double to_si(const SignalSpec& signal, std::int64_t raw) noexcept;
[[nodiscard]] bool to_raw(const SignalSpec& signal, double si, std::int64_t& raw) noexcept;

/// The frame's CRC over its data ID (the identifier, low byte then high byte, as AUTOSAR E2E
/// profile 1's DataIDMode "both bytes") and its payload past the CRC field.
[[nodiscard]] std::uint32_t frame_crc(const FrameLayout& layout, const CanFrame& frame) noexcept;

/// The counter's modulus (classic 15: 0..14 as E2E profile 1; FD 256).
[[nodiscard]] constexpr std::uint32_t counter_modulus(const FrameLayout& layout) noexcept {
  return static_cast<std::uint32_t>(layout.counter.raw_max) + 1;
}

/// Writes the frame: identifier, length, every carried field from values, the counter
/// (counter % modulus) and the CRC. false (frame unusable) when a value is not encodable
/// (to_raw).
[[nodiscard]] bool encode_frame(const FrameLayout& layout, const FieldValues& values,
                                std::uint32_t counter, CanFrame& frame) noexcept;

enum class DecodeStatus : std::uint8_t {
  kOk,
  kCorrupt,     ///< wrong length or FD flag, or the CRC does not match
  kOutOfRange,  ///< a raw value outside its signal's range (the counter included)
};

/// A frame's carried values, slot by slot (FrameLayout::slots), and its counter.
struct DecodedFrame {
  std::uint32_t counter = 0;
  std::array<double, kMaxSlotsPerFrame> values{};
};

/// Checks length, CRC and ranges, and decodes. Out of range: values and counter are still
/// filled (the counter is valid when the CRC is), so the receiver keeps the sequence.
[[nodiscard]] DecodeStatus decode_frame(const FrameLayout& layout, const CanFrame& frame,
                                        DecodedFrame& decoded) noexcept;

}  // namespace ambd::daemon::can
