#pragma once
// GET /api/v1/status and GET /metrics: the status board's snapshot as JSON (units in the key
// names) and in the Prometheus text format (version 0.0.4).
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "web/status_board.hpp"

namespace ambd::web {

[[nodiscard]] nlohmann::ordered_json status_json(const StatusSnapshot& s,
                                                 const std::vector<std::string>& axis_names);

/// web_sessions: the server's open connections; stream_clients: those of them on the stream.
[[nodiscard]] std::string metrics_text(const StatusSnapshot& s, std::size_t web_sessions,
                                       std::size_t stream_clients = 0);

}  // namespace ambd::web
