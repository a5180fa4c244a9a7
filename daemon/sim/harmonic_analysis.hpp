#pragma once
// Paper A's stability conditions and the eigenvalue theta schedule of a scenario's compound
// controller on its plant (control/design/harmonic_stability.hpp), as `ambd analyze --harmonic` and
// `ambd analyze --theta-schedule` print and write them.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/design/harmonic_stability.hpp"
#include "daemon/sim/scenario.hpp"

namespace ambd::daemon {

/// One rotor mode of a two-plane rotor (control/design/modal_reduction.hpp): its channel at each
/// speed (the gyroscopic coupling makes it depend on the speed) and the compound controller's
/// design as the mode sees it (its notch phase, G_cm's bearing mix).
struct HarmonicMode {
  std::string name;        ///< "translational", "conical"
  std::string key_prefix;  ///< of its keys in the schedule file: "" or "conical_"
  control::HarmonicDesign design;
  control::PlantAtSpeed plant_at;
};

/// The plane model of a scenario. One bearing plane (2 axes): its plant's first axis sampled at
/// the control rate (the plane must be isotropic and decoupled) and its compound controller's
/// design with the scenario's computation delay; modes empty. Two planes (4 axes): the
/// translational and the conical mode (plant and design are the translational mode's, at rest).
struct HarmonicModel {
  std::string scenario;
  control::SampledAxisPlant plant;
  control::HarmonicDesign design;
  std::vector<HarmonicMode> modes;
  [[nodiscard]] bool modal() const noexcept { return !modes.empty(); }
};

/// Throws config::ConfigError if the plant has no linearisation, is coupled or anisotropic (one
/// plane), is not mirror-symmetric or its linearisation not affine in the speed (two planes), or
/// the controller is not a compound controller (with modal_notch on two planes).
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
