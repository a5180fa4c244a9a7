#pragma once
// The JSON forms of sensor runout (docs/controller.md, "runout"): the "runout" section of a
// compensating controller's config, and the table form a calibration reports and a per-rotor
// file stores,
//   {"rotor": "...", "axes": [...], "per_axis": [[{"order", "amplitude_m", "phase_deg"}, ...]]}
// in the plant's form amplitude sin(order angle + phase). One reader and one writer, so that
// what ambd simulate reports, what the daemon stores and what a config loads are one format.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/controllers/compensation_control.hpp"
#include "control/controllers/runout_calibration.hpp"
#include "daemon/config/json_reader.hpp"

namespace ambd::config {

/// The orders and the slow-roll estimator of a "runout" section: {"orders",
/// "calibration_eps_rad_s", "calibration_theta_deg", "settle_tolerance", "table"}. Fills orders and
/// calibration (dt_s already set); returns the section, still open, so that
/// load_configured_runout_table can install its table once the controller exists (nullopt: no
/// section). Throws ConfigError.
[[nodiscard]] std::optional<ObjectReader> read_runout_section(
    ObjectReader& controller_section, std::vector<int>& orders,
    control::RunoutEstimatorParams& calibration);

/// Installs the section's "table" (inline, or the path of a stored table file) and finishes the
/// section. Throws ConfigError on a table that does not match the controller's orders and axes.
void load_configured_runout_table(std::optional<ObjectReader>& runout,
                                  control::CompensationControl& controller);

/// Reads a table in the form above into a copy of layout (its axes and orders; every order
/// listed once per axis). Keys "rotor", "axes", "description", "source", "calibrated",
/// "speed_hz", "revolution_change", "format" are documentation here (a stored file's are checked by
/// its loader). The result is valid(). Throws ConfigError "file:line: ...".
[[nodiscard]] control::RunoutTable read_runout_table(ObjectReader& r,
                                                     const control::RunoutTable& layout);

/// The table in that form (axis_names: one per axis of the table).
[[nodiscard]] nlohmann::json runout_table_json(const control::RunoutTable& table,
                                               std::span<const std::string> axis_names);

}  // namespace ambd::config
