#pragma once
// Paper A's stability conditions and the eigenvalue theta schedule of a scenario's compound
// controller on its plant (control/design/harmonic_stability.hpp), as `ambd analyze --harmonic` and
// `ambd analyze --theta-schedule` print and write them.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/design/harmonic_stability.hpp"
#include "daemon/config/plane_harmonic_model.hpp"
#include "daemon/sim/scenario.hpp"

namespace ambd::daemon {

/// The scenario's plane model (plane_harmonic_model.hpp). Throws config::ConfigError.
[[nodiscard]] HarmonicModel harmonic_model(const sim::Scenario& scenario);

/// (31)/(32) in both readings, the N1 range, and at each speed (36), (41) and the eigenvalues at
/// the design's theta.
[[nodiscard]] std::string harmonic_margins_text(const HarmonicModel& model,
                                                const std::vector<double>& speeds_hz,
                                                const control::HarmonicModelOptions& options);

/// One line per speed: samples per revolution, the stable theta intervals, (36)'s interval,
/// the chosen theta and margin, the spectral radius there.
[[nodiscard]] std::string theta_table_text(const std::vector<control::ThetaStability>& table);

/// The schedule file (config/supervisor/theta_schedule_*.json format): description, source,
/// points {speed_hz, theta_deg, margin_deg, stable_deg: [from, to], first_order_deg: [from, to]}.
/// Speeds without a stable theta are left out (the supervisor then has no theta there); throws
/// config::ConfigError if that leaves a hole inside the range (a table cannot say "none" between
/// two speeds) or fewer than two points.
[[nodiscard]] nlohmann::json theta_schedule_json(const HarmonicModel& model,
                                                 const std::vector<control::ThetaStability>& table,
                                                 const std::string& command);

/// The same for a modal model: one table per mode (model.modes' order, the same speeds); each
/// point carries every mode's keys with its key_prefix (conical_theta_deg, ...), and a speed
/// counts as stable only if every mode has a stable theta there.
[[nodiscard]] nlohmann::json theta_schedule_json(
    const HarmonicModel& model, const std::vector<std::vector<control::ThetaStability>>& tables,
    const std::string& command);

/// The schedule as the file is written: description and source, then one point per line.
[[nodiscard]] std::string theta_schedule_file_text(const nlohmann::json& schedule);

}  // namespace ambd::daemon
