#pragma once
// The body of POST /api/v1/commands, {"command": NAME, ...keys}: the operator-script command
// vocabulary (config::read_command, supervised form) without "t_s", so a command means the
// same in a script and over the API and is checked by the same reader.
#include <string_view>

#include "control/controllers/compensation_control.hpp"
#include "control/plant/plant.hpp"
#include "supervisor/operator_command.hpp"

namespace ambd::web {

/// The operator command body asks for (id 0: the inbox assigns one). Throws
/// config::ConfigError naming the line and key on malformed JSON, an unknown command or key,
/// a wrong type or a value out of range. Reads only what read_command reads of an operator
/// command: whether there is a compensation controller (never the plant's state).
[[nodiscard]] supervisor::OperatorCommand read_command_request(
    std::string_view body, const plant::Plant& plant,
    const control::CompensationControl* compensation);

}  // namespace ambd::web
