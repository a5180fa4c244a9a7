#pragma once
// The CAN rig: a Rig over a CanLink (SocketCAN, the UDP tunnel), speaking the rig protocol
// (docs/rig-protocol.md). Each read drains the link into the FrameReceiver, which judges and
// counts every frame, and builds the sample from the newest accepted fields; a period whose
// sensor frames have not come hands back the last sample, held, for at most hold_periods reads
// (RigStatus::kNoNewSample), then flags it stale: the loop's sensor-fault path lands (docs:
// "Timeouts"). The rig's status frame is its heartbeat: none for heartbeat_timeout_s is a rig
// fault (kError every read until it comes back). Its emergency frame, or its status saying
// Safe once it had been up, means the rig went safe by itself: kDeactivate, latched, with the
// rig's reason in why(). Each write sends the period's command frames (FrameTransmitter).
//
// Real-time safe after construction: read(), write(), wait_for_sample() and activate() make
// non-blocking link calls only (wait_for_sample polls to its deadline); configure() blocks up
// to configure_timeout_s (start-up, off the RT thread).
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "daemon/rig/can_link.hpp"
#include "daemon/rig/can_receiver.hpp"
#include "daemon/rig/can_transmitter.hpp"
#include "daemon/rig/rig.hpp"

namespace ambd::daemon {

struct CanRigConfig {
  can::Variant variant = can::Variant::kClassic;
  std::size_t axes = 2;  ///< 1..4
  double period_s = 1e-3;
  /// k: reads a sample is held for before it is flagged stale (docs/rig-protocol.md: 2).
  std::uint32_t hold_periods = 2;
  /// No valid status frame (sent every 10 ms) for this long: a rig fault.
  double heartbeat_timeout_s = 0.05;
  /// configure(): how long to wait for the rig's first status frame.
  double configure_timeout_s = 1.0;
  /// The receiver's (can_receiver.hpp): counter gaps taken as missing, and the plausibility
  /// limits, the rotor's fastest motion and the motor's fastest speed change.
  std::uint32_t max_lost_frames = 2;
  double max_displacement_rate_m_per_s = 1.0;
  double max_speed_rate_hz_per_s = 100.0;
};

/// The rig's State (the DBC's value table).
enum class RigState : std::uint8_t { kInit = 0, kReady = 1, kActive = 2, kSafe = 3 };

class CanRig final : public Rig {
 public:
  /// Takes the link. Throws std::invalid_argument for a bad config (start-up).
  CanRig(std::unique_ptr<can::CanLink> link, const CanRigConfig& config);

  [[nodiscard]] std::size_t axes() const noexcept override { return config_.axes; }
  /// Waits for the rig's first valid status frame (its state and dead-man time).
  RigStatus configure() noexcept override;
  /// Command frames flow from the next write; the hold and the heartbeat start now.
  RigStatus activate() noexcept override;
  /// No more command frames: the rig's dead-man takes it to its safe state.
  RigStatus deactivate() noexcept override;
  [[nodiscard]] const char* why() const noexcept override { return why_; }

  RigStatus read(RigSample& sample) noexcept override;
  RigStatus write(const RigCommand& command) noexcept override;
  [[nodiscard]] RigHealth health() const noexcept override;
  [[nodiscard]] const char* backend() const noexcept override { return "can"; }
  /// CLOCK_MONOTONIC since construction.
  [[nodiscard]] double time_s() const noexcept override;
  [[nodiscard]] bool can_pace() const noexcept override { return true; }
  /// Drains the link until every sensor frame of a period has come since the last read, or
  /// the deadline: true if the sample frames (displacement) have.
  bool wait_for_sample(std::int64_t deadline_ns) noexcept override;

  [[nodiscard]] RigState rig_state() const noexcept { return rig_state_; }
  /// The rig's dead-man time M [s] from its status frame (0 until one came).
  [[nodiscard]] double dead_man_s() const noexcept { return dead_man_s_; }
  [[nodiscard]] const can::FrameReceiver& receiver() const noexcept { return receiver_; }
  [[nodiscard]] const can::CanLink& link() const noexcept { return *link_; }

 private:
  void drain() noexcept;
  void take(const can::ReceivedFrame& received) noexcept;
  /// Every frame of the group (displacement, or all period frames) accepted since the last read.
  [[nodiscard]] bool fresh(bool displacement_only) const noexcept;
  void fill_sample(RigSample& sample) noexcept;
  void set_why(const char* text) noexcept;

  static constexpr std::size_t kMaxPeriodFrames = 4;
  struct PeriodFrame {
    std::uint32_t id = 0;
    bool displacement = false;  // carries displacement samples
    std::uint64_t accepted_at_read = 0;
  };

  std::unique_ptr<can::CanLink> link_;
  CanRigConfig config_;
  can::FrameReceiver receiver_;
  can::FrameTransmitter transmitter_;
  std::array<PeriodFrame, kMaxPeriodFrames> period_frames_{};
  std::size_t period_frame_count_ = 0;
  std::uint32_t status_id_ = 0;
  std::uint32_t emergency_id_ = 0;
  std::int64_t origin_ns_ = 0;

  bool active_ = false;
  bool rig_was_up_ = false;  // seen Ready or Active since activation
  bool deactivated_ = false;
  bool heartbeat_lost_ = false;
  std::int64_t last_status_ns_ = 0;
  std::int64_t newest_sample_ns_ = 0;
  RigState rig_state_ = RigState::kInit;
  double dead_man_s_ = 0.0;
  std::uint64_t status_frames_ = 0;
  std::uint64_t seq_ = 0;
  std::uint32_t age_ = 0;
  bool have_sample_ = false;
  RigSample held_{};
  can::FieldValues command_fields_{};
  std::array<can::CanFrame, can::kMaxFramesPerPeriod> out_{};
  RigHealth health_{};
  const char* why_ = "";
  std::array<char, 160> why_buffer_{};
};

}  // namespace ambd::daemon
