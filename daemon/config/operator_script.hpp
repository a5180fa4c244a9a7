#pragma once
// Timed operator commands: the supervised scenario's "commands" become operator commands
// (supervisor::OperatorCommand) through the loop's command queue, and `ambd run --script FILE`
// sends the same list to the running daemon on its wall clock, so that an unattended run
// (a run-in on the rig, a CI smoke test) is one file: levitate, set_speed,
// enable_compensation, land. docs/daemon.md, "Operator scripts".
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "control/controllers/compensation_control.hpp"
#include "control/plant/plant.hpp"
#include "daemon/config/timed_command.hpp"
#include "supervisor/operator_command.hpp"

namespace ambd::daemon {

/// The operator command a timed command is (calibrate_runout is the loop's own, rt_loop.hpp),
/// or nullopt for the ones that go to the controller directly or exist only without a
/// supervisor.
std::optional<supervisor::OperatorCommand> operator_command(const config::TimedCommand& c,
                                                            std::uint32_t id);

/// Reads {"description": ..., "commands": [{"t_s", "command", ...}]} (the scenario's command
/// schema, supervised form, t_s from the daemon's start) sorted by time. Only operator
/// commands: anything else is refused with its file:line (config::read_command's supervised
/// form). Throws config::ConfigError.
std::vector<config::TimedCommand> load_operator_script(
    const std::string& path, const plant::Plant& plant,
    const control::CompensationControl* compensation);

}  // namespace ambd::daemon
