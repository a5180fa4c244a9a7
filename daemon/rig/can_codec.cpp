#include "daemon/rig/can_codec.hpp"

#include <cmath>

#include "daemon/rig/can_crc.hpp"
#include "daemon/rig/rig_dbc.hpp"

namespace ambd::daemon::can {

std::span<const FrameLayout> all_layouts() noexcept {
  return dbc::kAllFrames;
}

const FrameLayout* find_layout(Variant variant, std::uint32_t id) noexcept {
  for (const FrameLayout& layout : dbc::kAllFrames) {
    if (layout.frame.id == id && layout.frame.variant == variant) return &layout;
  }
  return nullptr;
}

std::int64_t read_raw(const CanFrame& frame, const SignalSpec& signal) noexcept {
  std::uint64_t bits = 0;
  for (std::uint32_t i = 0; i < signal.length_bits; ++i) {
    const std::uint32_t bit = signal.start_bit + i;
    bits |= static_cast<std::uint64_t>((frame.data[bit / 8] >> (bit % 8)) & 1U) << i;
  }
  if (signal.is_signed && (bits >> (signal.length_bits - 1)) != 0) {
    bits |= ~std::uint64_t{0} << signal.length_bits;  // sign-extend
  }
  return static_cast<std::int64_t>(bits);
}

void write_raw(CanFrame& frame, const SignalSpec& signal, std::int64_t raw) noexcept {
  const auto bits = static_cast<std::uint64_t>(raw);
  for (std::uint32_t i = 0; i < signal.length_bits; ++i) {
    const std::uint32_t bit = signal.start_bit + i;
    const auto mask = static_cast<std::uint8_t>(1U << (bit % 8));
    if (((bits >> i) & 1U) != 0) {
      frame.data[bit / 8] = static_cast<std::uint8_t>(frame.data[bit / 8] | mask);
    } else {
      frame.data[bit / 8] = static_cast<std::uint8_t>(frame.data[bit / 8] & ~mask);
    }
  }
}

double to_si(const SignalSpec& signal, std::int64_t raw) noexcept {
  return (static_cast<double>(raw) * signal.factor + signal.offset) * signal.si_per_unit;
}

bool to_raw(const SignalSpec& signal, double value_si, std::int64_t& raw) noexcept {
  if (!std::isfinite(value_si)) return false;
  const double steps = (value_si / signal.si_per_unit - signal.offset) / signal.factor;
  // Reject before rounding: a huge value would not fit the integer conversion.
  if (steps < static_cast<double>(signal.raw_min) - 1.0 ||
      steps > static_cast<double>(signal.raw_max) + 1.0) {
    return false;
  }
  const auto rounded = static_cast<std::int64_t>(std::llround(steps));
  raw = rounded < signal.raw_min ? signal.raw_min
                                 : (rounded > signal.raw_max ? signal.raw_max : rounded);
  return true;
}

std::uint32_t frame_crc(const FrameLayout& layout, const CanFrame& frame) noexcept {
  const std::array<std::uint8_t, 2> data_id{static_cast<std::uint8_t>(layout.frame.id & 0xFFU),
                                            static_cast<std::uint8_t>(layout.frame.id >> 8)};
  const std::size_t crc_bytes = layout.crc.length_bits / 8U;
  const std::span<const std::uint8_t> payload(frame.data.data() + crc_bytes,
                                              layout.frame.length_bytes - crc_bytes);
  if (layout.frame.variant == Variant::kFd) {
    return crc16_finish(crc16_update(crc16_update(kCrc16Init, data_id), payload));
  }
  return crc8_finish(crc8_update(crc8_update(kCrc8Init, data_id), payload));
}

bool encode_frame(const FrameLayout& layout, const FieldValues& values, std::uint32_t counter,
                  CanFrame& frame) noexcept {
  frame.id = layout.frame.id;
  frame.length = layout.frame.length_bytes;
  frame.fd = layout.frame.variant == Variant::kFd;
  frame.data.fill(0);
  for (std::size_t s = 0; s < layout.slot_count; ++s) {
    const FieldSlot& slot = layout.slots[s];
    std::int64_t raw = 0;
    if (!to_raw(slot.signal, values[index(slot.field)], raw)) return false;
    write_raw(frame, slot.signal, raw);
  }
  write_raw(frame, layout.counter, counter % counter_modulus(layout));
  write_raw(frame, layout.crc, frame_crc(layout, frame));
  return true;
}

DecodeStatus decode_frame(const FrameLayout& layout, const CanFrame& frame,
                          DecodedFrame& decoded) noexcept {
  if (frame.length != layout.frame.length_bytes ||
      frame.fd != (layout.frame.variant == Variant::kFd)) {
    return DecodeStatus::kCorrupt;
  }
  if (static_cast<std::uint32_t>(read_raw(frame, layout.crc)) != frame_crc(layout, frame)) {
    return DecodeStatus::kCorrupt;
  }
  auto status = DecodeStatus::kOk;
  const std::int64_t counter = read_raw(frame, layout.counter);
  decoded.counter = static_cast<std::uint32_t>(counter);
  if (counter > layout.counter.raw_max) status = DecodeStatus::kOutOfRange;
  for (std::size_t s = 0; s < layout.slot_count; ++s) {
    const SignalSpec& signal = layout.slots[s].signal;
    const std::int64_t raw = read_raw(frame, signal);
    if (raw < signal.raw_min || raw > signal.raw_max) status = DecodeStatus::kOutOfRange;
    decoded.values[s] = to_si(signal, raw);
  }
  return status;
}

}  // namespace ambd::daemon::can
