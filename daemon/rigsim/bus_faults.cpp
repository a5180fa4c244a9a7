#include "daemon/rigsim/bus_faults.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>

#include "daemon/rig/can_codec.hpp"

namespace ambd::rigsim {

using daemon::can::CanFrame;
using daemon::can::LinkStatus;

namespace {
constexpr std::array<const char*, kBusFaultKindCount> kNames{
    "drop",         "delay",   "duplicate", "reorder", "corrupt_crc", "corrupt_recomputed_crc",
    "stop_sending", "bus_off", "flood"};

void add_counters(daemon::can::LinkHealth& into, const daemon::can::LinkHealth& h) noexcept {
  into.frames_sent += h.frames_sent;
  into.frames_received += h.frames_received;
  into.send_busy += h.send_busy;
  into.send_errors += h.send_errors;
  into.receive_errors += h.receive_errors;
  into.malformed += h.malformed;
}
}  // namespace

const char* fault_name(BusFaultKind kind) noexcept {
  return kNames[static_cast<std::size_t>(kind)];
}

std::optional<BusFaultKind> fault_kind_named(std::string_view name) noexcept {
  for (std::size_t k = 0; k < kBusFaultKindCount; ++k) {
    if (name == kNames[k]) return static_cast<BusFaultKind>(k);
  }
  return std::nullopt;
}

BusFaultStage::BusFaultStage(daemon::can::Variant variant, LinkFactory open)
    : variant_(variant), open_(std::move(open)), link_(open_()) {
  if (!link_) throw std::invalid_argument("bus fault stage: no link");
}

bool BusFaultStage::active(BusFaultKind kind) const noexcept {
  return running_[static_cast<std::size_t>(kind)].on;
}

void BusFaultStage::start(const BusFault& fault, std::uint64_t period) {
  Running& r = run(fault.kind);
  if (r.on) stop(fault.kind);
  r = Running{.on = true,
              .start = period,
              .until = period + std::max<std::uint64_t>(fault.periods, 1),
              .fault = fault};
  ++counts_.started[static_cast<std::size_t>(fault.kind)];
  if (fault.kind == BusFaultKind::kBusOff && link_) {
    add_counters(closed_health_, link_->health());
    link_.reset();  // closes the socket: ambd's datagrams now meet a closed port
  }
}

void BusFaultStage::stop(BusFaultKind kind) {
  Running& r = run(kind);
  r.on = false;
  if (kind == BusFaultKind::kReorder) {
    for (const CanFrame& f : held_) out(f, 0);
    held_.clear();
  }
  if (kind == BusFaultKind::kBusOff && !link_) {
    try {
      link_ = open_();
    } catch (const std::exception&) {
      ++counts_.link_reopen_failures;  // tried again next period
      r.on = true;
      r.until = period_ + 1;
    }
  }
}

void BusFaultStage::begin_period(std::uint64_t period, std::int64_t now_ns) {
  period_ = period;
  for (std::size_t k = 0; k < kBusFaultKindCount; ++k) {
    if (running_[k].on && period >= running_[k].until) stop(static_cast<BusFaultKind>(k));
  }
  const Running& flood = run(BusFaultKind::kFlood);
  if (flood.on) {
    for (std::uint32_t n = 0; n < flood.fault.flood_frames; ++n) {
      CanFrame f;
      f.id = flood.fault.flood_id;
      f.fd = variant_ == daemon::can::Variant::kFd;
      f.length = 8;
      ++flood_counter_;
      for (std::size_t b = 0; b < f.length; ++b) {
        f.data[b] = static_cast<std::uint8_t>((flood_counter_ >> (8 * (b % 4))) ^ (0x5A + b));
      }
      affected(BusFaultKind::kFlood);
      out(f, now_ns);
    }
  }
}

void BusFaultStage::corrupt_recomputed(CanFrame& frame) const noexcept {
  const daemon::can::FrameLayout* layout = daemon::can::find_layout(variant_, frame.id);
  if (layout == nullptr) return;
  for (std::size_t s = 0; s < layout->slot_count; ++s) {
    const daemon::can::FieldSlot& slot = layout->slots[s];
    if (slot.field != daemon::can::Field::kDisplacement1) continue;
    const double step_m = slot.signal.factor * slot.signal.si_per_unit;
    const auto jump = static_cast<std::int64_t>(std::llround(run_jump_m_ / step_m));
    const std::int64_t raw = std::clamp(daemon::can::read_raw(frame, slot.signal) + jump,
                                        slot.signal.raw_min, slot.signal.raw_max);
    daemon::can::write_raw(frame, slot.signal, raw);
    daemon::can::write_raw(frame, layout->crc, daemon::can::frame_crc(*layout, frame));
  }
}

void BusFaultStage::send(const CanFrame& frame, bool sample, std::int64_t now_ns) {
  if (active(BusFaultKind::kBusOff)) {
    affected(BusFaultKind::kBusOff);
    return;
  }
  if (active(BusFaultKind::kStopSending)) {
    affected(BusFaultKind::kStopSending);
    return;
  }
  if (!sample) {
    out(frame, now_ns);
    return;
  }
  if (active(BusFaultKind::kDrop)) {
    affected(BusFaultKind::kDrop);
    return;
  }
  CanFrame f = frame;
  if (active(BusFaultKind::kCorruptCrc)) {
    f.data[f.length - 1] ^= 0x01;  // one bit: a CRC-8 or CRC-16 always sees it
    affected(BusFaultKind::kCorruptCrc);
  }
  if (active(BusFaultKind::kCorruptRecomputedCrc)) {
    run_jump_m_ = run(BusFaultKind::kCorruptRecomputedCrc).fault.jump_m;
    corrupt_recomputed(f);
    affected(BusFaultKind::kCorruptRecomputedCrc);
  }
  if (active(BusFaultKind::kReorder) && (period_ - run(BusFaultKind::kReorder).start) % 2 == 0) {
    held_.push_back(f);  // sent after the next period's frames
    affected(BusFaultKind::kReorder);
    return;
  }
  out(f, now_ns);
  if (active(BusFaultKind::kDuplicate)) {
    out(f, now_ns);
    affected(BusFaultKind::kDuplicate);
  }
}

void BusFaultStage::end_period(std::int64_t now_ns) {
  if (active(BusFaultKind::kReorder) && (period_ - run(BusFaultKind::kReorder).start) % 2 == 1) {
    for (const CanFrame& f : held_) out(f, now_ns);
    held_.clear();
  }
  while (!delayed_.empty() && delayed_.front().due_ns <= now_ns) {
    put_on_link(delayed_.front().frame);
    delayed_.pop_front();
  }
}

void BusFaultStage::out(const CanFrame& frame, std::int64_t now_ns) {
  // Behind a delayed frame everything waits its turn: a slower path keeps the order.
  if (active(BusFaultKind::kDelay)) {
    const auto delay_ns =
        static_cast<std::int64_t>(std::llround(run(BusFaultKind::kDelay).fault.delay_s * 1e9));
    delayed_.push_back({now_ns + delay_ns, frame});
    affected(BusFaultKind::kDelay);
    return;
  }
  if (!delayed_.empty()) {
    delayed_.push_back({now_ns, frame});
    return;
  }
  put_on_link(frame);
}

void BusFaultStage::put_on_link(const CanFrame& frame) {
  if (!link_) return;
  if (link_->send(frame) == LinkStatus::kOk) {
    ++sent_ok_;
  } else {
    ++sent_failed_;
  }
}

LinkStatus BusFaultStage::receive(daemon::can::ReceivedFrame& out) noexcept {
  if (!link_) return LinkStatus::kNoFrame;
  return link_->receive(out);
}

daemon::can::LinkHealth BusFaultStage::link_health() const noexcept {
  daemon::can::LinkHealth h = closed_health_;
  if (link_) add_counters(h, link_->health());
  return h;
}

}  // namespace ambd::rigsim
