#pragma once
// GET /api/v1/supervisor: the supervisor's states and its transition table (the same table
// Supervisor::update() walks and docs/supervisor.md shows), and the theta schedule with its
// stable band, for the dashboard's state diagram and its speed-theta plot.
#include <span>

#include <nlohmann/json.hpp>

#include "supervisor/config.hpp"

namespace ambd::web {

[[nodiscard]] nlohmann::ordered_json supervisor_json(
    std::span<const supervisor::SchedulePoint> theta_schedule);

}  // namespace ambd::web
