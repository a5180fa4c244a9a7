#pragma once
// Bus faults amb-rig-sim injects on command, between its firmware and the link: what a
// receiver at ambd's end then sees (docs/rig-protocol.md, "amb-rig-sim"). Each fault lasts a
// number of control periods and acts on the rig's frames:
//   drop, duplicate, reorder, corrupt_crc, corrupt_recomputed_crc: the control-period
//     (sample) frames only, the frames the receiver's sequence and plausibility checks judge;
//   delay: every frame, held back by delay_s and sent in order (a slower path, not a loss);
//   stop_sending: every frame encoded (its counter advances) and not sent;
//   bus_off: the rig's node off the bus: its link is closed for the fault's periods, so
//     nothing reaches ambd and ambd's commands find no one (on UDP its sends fail with
//     ECONNREFUSED or vanish; the rig's dead-man sees no command), then reopened on the same
//     port (the controller's recovery after 128 x 11 recessive bits);
//   flood: flood_frames foreign frames each period with identifier flood_id, below (before, in
//     arbitration) every frame of the protocol: a receiver must skip them as unknown.
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "daemon/rig/can_link.hpp"
#include "daemon/rig/can_spec.hpp"

namespace ambd::rigsim {

enum class BusFaultKind : std::uint8_t {
  kDrop,
  kDelay,
  kDuplicate,
  kReorder,
  kCorruptCrc,
  kCorruptRecomputedCrc,
  kStopSending,
  kBusOff,
  kFlood,
};
inline constexpr std::size_t kBusFaultKindCount = 9;
[[nodiscard]] const char* fault_name(BusFaultKind kind) noexcept;
[[nodiscard]] std::optional<BusFaultKind> fault_kind_named(std::string_view name) noexcept;

struct BusFault {
  BusFaultKind kind = BusFaultKind::kDrop;
  std::uint64_t periods = 1;       ///< how many control periods it lasts, from its start
  double delay_s = 0.005;          ///< delay: how late every frame arrives
  double jump_m = 200e-6;          ///< corrupt_recomputed_crc: added to Displacement1
  std::uint32_t flood_frames = 8;  ///< flood: foreign frames per period
  std::uint32_t flood_id = 0x010;  ///< flood: their identifier, below the protocol's
};

struct BusFaultCounts {
  std::array<std::uint64_t, kBusFaultKindCount> started{};
  std::array<std::uint64_t, kBusFaultKindCount> frames_affected{};  ///< frames it changed or kept
  std::uint64_t link_reopen_failures = 0;
};

class BusFaultStage {
 public:
  using LinkFactory = std::function<std::unique_ptr<daemon::can::CanLink>()>;
  /// Opens the link (open() may throw: start-up).
  BusFaultStage(daemon::can::Variant variant, LinkFactory open);

  /// Starts fault at period (a fault of the same kind still running is replaced).
  void start(const BusFault& fault, std::uint64_t period);
  /// The start of control period `period`: ends expired faults (a bus-off's link reopened,
  /// reordered frames released), sends the flood.
  void begin_period(std::uint64_t period, std::int64_t now_ns);
  /// One of the rig's frames; sample: a control-period frame.
  void send(const daemon::can::CanFrame& frame, bool sample, std::int64_t now_ns);
  /// The end of the period: reordered frames held since the last period go out after this
  /// period's, delayed frames that are due go out.
  void end_period(std::int64_t now_ns);
  /// The next frame from ambd; kNoFrame while the link is off the bus.
  daemon::can::LinkStatus receive(daemon::can::ReceivedFrame& out) noexcept;

  [[nodiscard]] bool active(BusFaultKind kind) const noexcept;
  [[nodiscard]] const BusFaultCounts& counts() const noexcept { return counts_; }
  /// Send results on the link: kOk, kBusy, kError.
  [[nodiscard]] std::uint64_t sent_ok() const noexcept { return sent_ok_; }
  [[nodiscard]] std::uint64_t sent_failed() const noexcept { return sent_failed_; }
  /// The link's health, summed over its openings (a bus-off reopens it).
  [[nodiscard]] daemon::can::LinkHealth link_health() const noexcept;

 private:
  struct Running {
    bool on = false;
    std::uint64_t start = 0;
    std::uint64_t until = 0;  // first period it no longer acts
    BusFault fault{};
  };
  struct Delayed {
    std::int64_t due_ns = 0;
    daemon::can::CanFrame frame{};
  };
  Running& run(BusFaultKind kind) noexcept { return running_[static_cast<std::size_t>(kind)]; }
  void affected(BusFaultKind kind) noexcept {
    ++counts_.frames_affected[static_cast<std::size_t>(kind)];
  }
  void stop(BusFaultKind kind);
  void corrupt_recomputed(daemon::can::CanFrame& frame) const noexcept;
  void out(const daemon::can::CanFrame& frame, std::int64_t now_ns);
  void put_on_link(const daemon::can::CanFrame& frame);

  daemon::can::Variant variant_;
  LinkFactory open_;
  std::unique_ptr<daemon::can::CanLink> link_;
  daemon::can::LinkHealth closed_health_{};  // the links a bus-off closed
  std::array<Running, kBusFaultKindCount> running_{};
  std::uint64_t period_ = 0;
  std::vector<daemon::can::CanFrame> held_;  // reorder: last period's sample frames
  std::deque<Delayed> delayed_;
  std::uint32_t flood_counter_ = 0;
  double run_jump_m_ = 0.0;  // corrupt_recomputed_crc: the running fault's jump
  BusFaultCounts counts_{};
  std::uint64_t sent_ok_ = 0;
  std::uint64_t sent_failed_ = 0;
};

}  // namespace ambd::rigsim
