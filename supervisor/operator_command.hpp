#pragma once
// Operator commands: what the web API (and scenarios) ask of the supervisor. They arrive from a
// non-real-time thread through a queue the daemon owns; the real-time loop hands at most one per
// period to Supervisor::update() and returns the reply to the sender by id.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "supervisor/reason.hpp"
#include "supervisor/state.hpp"

namespace ambd::supervisor {

enum class CommandType : std::uint8_t {
  kLevitate,             ///< idle -> levitating
  kLand,                 ///< any coils-on state but landing -> landing
  kEnableCompensation,   ///< levitated or fallback -> compensating
  kDisableCompensation,  ///< compensating or fallback -> levitated
  kSetSpeed,             ///< the motor speed target [Hz], while levitated (any mode)
  kReset,                ///< faulted -> idle
  /// A slow-roll runout calibration for duration_s, while levitated: the daemon's loop runs it
  /// (daemon/rt/rt_loop.hpp), the supervisor's table has no row for it.
  kCalibrateRunout,
};

/// Trivially copyable, so it can travel through a lock-free queue.
struct OperatorCommand {
  CommandType type = CommandType::kLevitate;
  double speed_hz = 0.0;                   ///< kSetSpeed: the target
  std::optional<CompensationParts> parts;  ///< kEnableCompensation: default from the config
  std::uint32_t id = 0;                    ///< echoed in the reply
  double duration_s = 0.0;                 ///< kCalibrateRunout: how long it measures

  static OperatorCommand levitate(std::uint32_t id = 0) {
    return {CommandType::kLevitate, 0.0, {}, id};
  }
  static OperatorCommand land(std::uint32_t id = 0) { return {CommandType::kLand, 0.0, {}, id}; }
  static OperatorCommand enable_compensation(std::optional<CompensationParts> parts = {},
                                             std::uint32_t id = 0) {
    return {CommandType::kEnableCompensation, 0.0, parts, id};
  }
  static OperatorCommand disable_compensation(std::uint32_t id = 0) {
    return {CommandType::kDisableCompensation, 0.0, {}, id};
  }
  static OperatorCommand set_speed(double speed_hz, std::uint32_t id = 0) {
    return {CommandType::kSetSpeed, speed_hz, {}, id};
  }
  static OperatorCommand reset(std::uint32_t id = 0) { return {CommandType::kReset, 0.0, {}, id}; }
  static OperatorCommand calibrate_runout(double duration_s, std::uint32_t id = 0) {
    return {CommandType::kCalibrateRunout, 0.0, {}, id, duration_s};
  }
};

/// The reason (event column of the transition table) a command stands for.
[[nodiscard]] Reason reason_of(CommandType type) noexcept;
/// "levitate", "land", "enable_compensation", "disable_compensation", "set_speed", "reset",
/// "calibrate_runout".
[[nodiscard]] std::string_view to_string(CommandType type) noexcept;
/// The command of that name (as to_string spells it), for the web API; nothing if unknown.
[[nodiscard]] std::optional<CommandType> parse_command_type(std::string_view name) noexcept;

/// The answer to one command: accepted, or refused with the reason.
struct CommandReply {
  std::uint32_t id = 0;
  CommandType type = CommandType::kLevitate;
  bool accepted = false;
  Reason reason = Reason::kNone;  ///< why refused (kNone when accepted)
};

/// Not real-time safe (allocates): for logs and the web API.
[[nodiscard]] std::string to_string(const CommandReply& reply);

}  // namespace ambd::supervisor
