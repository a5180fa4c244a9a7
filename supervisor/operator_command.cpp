#include "supervisor/operator_command.hpp"

namespace ambd::supervisor {

Reason reason_of(CommandType type) noexcept {
  switch (type) {
    case CommandType::kLevitate:
      return Reason::kLevitateCommand;
    case CommandType::kLand:
      return Reason::kLandCommand;
    case CommandType::kEnableCompensation:
      return Reason::kEnableCompensationCommand;
    case CommandType::kDisableCompensation:
      return Reason::kDisableCompensationCommand;
    case CommandType::kSetSpeed:
      return Reason::kSetSpeedCommand;
    case CommandType::kReset:
      return Reason::kResetCommand;
    case CommandType::kCalibrateRunout:
      return Reason::kCalibrateRunoutCommand;
  }
  return Reason::kNone;
}

std::string_view to_string(CommandType type) noexcept {
  return to_string(reason_of(type));
}

std::optional<CommandType> parse_command_type(std::string_view name) noexcept {
  for (CommandType t :
       {CommandType::kLevitate, CommandType::kLand, CommandType::kEnableCompensation,
        CommandType::kDisableCompensation, CommandType::kSetSpeed, CommandType::kReset,
        CommandType::kCalibrateRunout}) {
    if (to_string(t) == name) return t;
  }
  return std::nullopt;
}

std::string to_string(const CommandReply& reply) {
  std::string s = "command ";
  s += std::to_string(reply.id);
  s += ' ';
  s += to_string(reply.type);
  if (reply.accepted) {
    s += ": accepted";
  } else {
    s += ": refused (";
    s += to_string(reply.reason);
    s += ')';
  }
  return s;
}

}  // namespace ambd::supervisor
