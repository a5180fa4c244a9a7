#pragma once
// The design plant's bearing force constants per axis (docs/web-api.md, "Stream"): the stream's
// force estimate k_x x + k_i i, all a real rig can show of the bearing force (the sim rig also
// gives its plant's own). From the plant's parameter file and the config's overrides.
#include <cstddef>
#include <optional>

#include "control/dsp/axes.hpp"
#include "daemon/config/json_reader.hpp"

namespace ambd::daemon {

struct DesignForce {
  control::AxisArray k_x_N_m{};  ///< displacement stiffness (the plant files' sign: > 0)
  control::AxisArray k_i_N_A{};  ///< current gain
};

/// Model A: k_x, k_i on both axes; model C: k_x_A, k_i_A on plane A's axes, k_x_B, k_i_B on B's;
/// model B (the hybrid bearing, whose force is not linear in the current alone): none. For a
/// plant section make_plant() has already validated.
[[nodiscard]] std::optional<DesignForce> design_force(const config::ObjectReader& plant_section);

}  // namespace ambd::daemon
