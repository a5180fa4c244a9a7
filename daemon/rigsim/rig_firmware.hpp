#pragma once
// The rig firmware's state machine as amb-rig-sim emulates it (docs/rig-protocol.md, "The
// rig's dead-man"): Init until the first valid command, Ready (coils off) and Active (coils
// on) as the commands' CoilsEnable says, and Safe when no valid command came for the dead-man
// time M. Out of Safe only to Ready, and only after valid commands with CoilsEnable = 0 for
// the re-activation time (100 ms): a command stream that merely resumes does not re-energise
// the coils. Pure logic on the caller's clock (CLOCK_MONOTONIC ns), so a test can drive it.
#include <array>
#include <cstdint>

namespace ambd::rigsim {

/// The DBC's State value table (RigStatus.State: 0 Init, 1 Ready, 2 Active, 3 Safe).
enum class FirmwareState : std::uint8_t { kInit = 0, kReady = 1, kActive = 2, kSafe = 3 };
inline constexpr std::size_t kFirmwareStateCount = 4;
[[nodiscard]] const char* state_name(FirmwareState state) noexcept;

struct FirmwareConfig {
  std::int64_t dead_man_ns = 20'000'000;       ///< M: no valid command this long -> Safe
  std::int64_t reactivation_ns = 100'000'000;  ///< CoilsEnable = 0 this long: Safe -> Ready
};

class RigFirmware {
 public:
  /// Throws std::invalid_argument for a dead-man time outside the DBC's 1..250 ms or a
  /// negative re-activation time.
  explicit RigFirmware(const FirmwareConfig& config);

  /// A command the receiver accepted (valid: CRC, counter, range), at now_ns.
  void on_valid_command(std::int64_t now_ns, bool coils_enable) noexcept;
  /// Advances the clock to now_ns: the dead-man. True when it went Safe in this call.
  bool tick(std::int64_t now_ns) noexcept;

  [[nodiscard]] FirmwareState state() const noexcept { return state_; }
  /// Whether the amplifiers may be on (Active).
  [[nodiscard]] bool coils_allowed() const noexcept { return state_ == FirmwareState::kActive; }
  [[nodiscard]] std::uint64_t dead_man_events() const noexcept { return dead_man_events_; }
  /// Dead-man events while Active: the rotor was dropped on its touchdown bearings.
  [[nodiscard]] std::uint64_t drops() const noexcept { return drops_; }
  [[nodiscard]] std::uint64_t reactivations() const noexcept { return reactivations_; }
  /// Time spent in each state [ns], up to the last tick.
  [[nodiscard]] std::int64_t time_in_ns(FirmwareState state) const noexcept {
    return time_in_ns_[static_cast<std::size_t>(state)];
  }
  [[nodiscard]] const FirmwareConfig& config() const noexcept { return config_; }

 private:
  void enter(FirmwareState next, std::int64_t now_ns) noexcept;

  FirmwareConfig config_;
  FirmwareState state_ = FirmwareState::kInit;
  bool has_command_ = false;
  std::int64_t last_valid_ns_ = 0;
  bool clearing_ = false;  // Safe: valid CoilsEnable = 0 commands since clear_since_ns_
  std::int64_t clear_since_ns_ = 0;
  bool has_clock_ = false;
  std::int64_t clock_ns_ = 0;
  std::array<std::int64_t, kFirmwareStateCount> time_in_ns_{};
  std::uint64_t dead_man_events_ = 0;
  std::uint64_t drops_ = 0;
  std::uint64_t reactivations_ = 0;
};

}  // namespace ambd::rigsim
