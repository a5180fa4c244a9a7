#include "daemon/rigsim/rig_firmware.hpp"

#include <stdexcept>
#include <string>

namespace ambd::rigsim {

const char* state_name(FirmwareState state) noexcept {
  switch (state) {
    case FirmwareState::kInit:
      return "init";
    case FirmwareState::kReady:
      return "ready";
    case FirmwareState::kActive:
      return "active";
    case FirmwareState::kSafe:
      return "safe";
  }
  return "?";
}

RigFirmware::RigFirmware(const FirmwareConfig& config) : config_(config) {
  // The DBC's DeadManTimeout carries 1..250 ms in whole milliseconds.
  if (config.dead_man_ns < 1'000'000 || config.dead_man_ns > 250'000'000 ||
      config.dead_man_ns % 1'000'000 != 0) {
    throw std::invalid_argument("dead-man time " + std::to_string(config.dead_man_ns / 1'000'000) +
                                " ms: whole milliseconds in 1..250 (the DBC's DeadManTimeout)");
  }
  if (config.reactivation_ns < 0) {
    throw std::invalid_argument("re-activation time must be >= 0");
  }
}

void RigFirmware::enter(FirmwareState next, std::int64_t now_ns) noexcept {
  (void)tick(now_ns);  // the time so far belongs to the state being left
  state_ = next;
  clearing_ = false;
}

void RigFirmware::on_valid_command(std::int64_t now_ns, bool coils_enable) noexcept {
  (void)tick(now_ns);
  has_command_ = true;
  last_valid_ns_ = now_ns;
  switch (state_) {
    case FirmwareState::kInit:
      enter(FirmwareState::kReady, now_ns);  // Active needs a second command: one in Ready
      break;
    case FirmwareState::kReady:
      if (coils_enable) enter(FirmwareState::kActive, now_ns);
      break;
    case FirmwareState::kActive:
      if (!coils_enable) enter(FirmwareState::kReady, now_ns);
      break;
    case FirmwareState::kSafe:
      if (coils_enable) {
        clearing_ = false;  // ambd still asks for the coils: not a re-activation
      } else if (!clearing_) {
        clearing_ = true;
        clear_since_ns_ = now_ns;
      } else if (now_ns - clear_since_ns_ >= config_.reactivation_ns) {
        enter(FirmwareState::kReady, now_ns);
        ++reactivations_;
      }
      break;
  }
}

bool RigFirmware::tick(std::int64_t now_ns) noexcept {
  if (has_clock_ && now_ns > clock_ns_) {
    time_in_ns_[static_cast<std::size_t>(state_)] += now_ns - clock_ns_;
  }
  if (!has_clock_ || now_ns > clock_ns_) clock_ns_ = now_ns;
  has_clock_ = true;
  if (!has_command_ || now_ns - last_valid_ns_ <= config_.dead_man_ns) return false;
  if (state_ == FirmwareState::kSafe) {
    clearing_ = false;  // a gap in Safe starts the re-activation time again
    return false;
  }
  if (state_ == FirmwareState::kActive) ++drops_;
  ++dead_man_events_;
  state_ = FirmwareState::kSafe;
  clearing_ = false;
  return true;
}

}  // namespace ambd::rigsim
