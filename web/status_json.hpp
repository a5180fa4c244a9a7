#pragma once
// GET /api/v1/status: the status board's snapshot as JSON (units in the key names); the same
// snapshot in the Prometheus text format is metrics_text.hpp's.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "web/status_board.hpp"

namespace ambd::web {

[[nodiscard]] nlohmann::ordered_json status_json(const StatusSnapshot& s,
                                                 const std::vector<std::string>& axis_names);

}  // namespace ambd::web
