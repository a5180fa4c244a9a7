#pragma once
// Builds the built-in plant a config names (model A, B or C) from its parameter file, with
// overrides, the initial placement of the rotor and the scenario's disturbances.
// The keys are documented in docs/plant.md.
#include <cstdint>
#include <memory>

#include <vector>

#include "control/plant/hybrid_bearing.hpp"
#include "control/plant/linear_model.hpp"
#include "control/plant/plant.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/plant_params.hpp"

namespace ambd::daemon {

/// plant_section:
///   {"model": "A" | "B" | "C",
///    "params": "../plants/paper_a.json"       (required; absolute, or relative to the
///                                               folder of the file it is written in),
///    "overrides": {"k_x": 2.24e6, ...}         (optional; keys of the params file, numbers
///                                               in the file's units),
///    "initial": {"on_touchdown": true} | {"x_m": .., "y_m": ..}   (optional; model C also
///               "slope_x_rad", "slope_y_rad"; default: resting on the touchdown ring),
///    "sub_steps": n                            (optional; RK4 sub-steps per control period,
///                                               default plant::default_sub_steps()),
///    "integration": "exact" | "rk4"            (optional, models A and C; default "exact":
///                                               exact steps away from the ring, see
///                                               plant::Integration)}
/// disturbances_section (may be null: the params file's values stand):
///   {"unbalance": {"eccentricity_m", "phase_deg"}, "runout": [{"order", "amplitude_m",
///    "phase_deg"}], "noise": {"rms_m", "current_rms_A"}}, see apply_disturbances().
/// Both sections are finished (unknown keys are errors). Throws config::ConfigError with
/// file:line for anything that cannot be used.
[[nodiscard]] std::unique_ptr<plant::Plant> make_plant(config::ObjectReader& plant_section,
                                                       config::ObjectReader* disturbances_section,
                                                       std::uint64_t seed, double control_period_s);

/// Model B's parameter keys with their units and ranges (the whole key set of its file,
/// config/plants/paper_b.json), for load_plant_params() and apply_overrides().
[[nodiscard]] std::vector<ParamSpec> model_b_param_specs();

/// The bearing of eqs (3)-(7) with its rotor (mass, gravity, magnetic centre) from a model B
/// parameter set.
[[nodiscard]] plant::HybridBearingParams hybrid_bearing_params(const PlantParamSet& set);

/// A plant parameter the daemon and the supervised simulator need beyond the plant (the
/// touchdown clearance for the supervisor's zones, the amplifier limit for the limiter): the
/// params file's value, or the plant section's override of it. For a plant section
/// make_plant() has already validated.
[[nodiscard]] double plant_param(const config::ObjectReader& plant_section, const std::string& key);

/// For analysis code: the plant's linearisation interface, or nullptr if it has none.
[[nodiscard]] inline const plant::Linearisable* linearisable(const plant::Plant& p) noexcept {
  return dynamic_cast<const plant::Linearisable*>(&p);
}

}  // namespace ambd::daemon
