#pragma once
// Reads the supervisor's config section (docs/supervisor.md): every key optional with the
// defaults of supervisor/config.hpp, unknown keys rejected, the whole validated by
// supervisor::config_problem().
#include <cstddef>
#include <vector>

#include "daemon/config/json_reader.hpp"
#include "supervisor/config.hpp"

namespace ambd::config {

/// section: the "supervisor" object. axes and the minimum clearance come from the plant; the
/// section may override the clearance ("min_clearance_m", e.g. a rig whose touchdown bearing
/// is tighter than the plant model's). The theta schedule is inline (an array of
/// {"speed_hz", "theta_deg" | "theta_rad"}) or the path of a file {"points": [...]}. Throws
/// ConfigError naming the file, line and key.
supervisor::SupervisorConfig read_supervisor_config(ObjectReader& section, std::size_t axes,
                                                    double min_clearance_m);

/// The "supervisor" key of a daemon config or scenario: a section object, or the path of a
/// file {"description", "supervisor": {...}} (config/supervisor/supervisor.json); absent: the
/// defaults. Throws ConfigError.
supervisor::SupervisorConfig read_supervisor_value(ObjectReader& root, std::size_t axes,
                                                   double min_clearance_m);

/// The points of a theta schedule array (shared by the inline form and schedule files).
std::vector<supervisor::SchedulePoint> read_theta_schedule(const ArrayReader& points);

}  // namespace ambd::config
