#pragma once
// The "generalized_notch" controller kind: PID + Herzog's generalized notch filter, its gain
// matrices designed at load time from a design plant (docs/controller.md).
#include <cstddef>
#include <memory>

#include "control/controllers/controller.hpp"
#include "control/controllers/pid.hpp"
#include "control/dsp/axes.hpp"
#include "daemon/config/json_reader.hpp"

namespace ambd::config {

/// section: the controller section (its "pid" and "bias_A" already read into pid and bias_A).
/// Reads "design_plant", "generalized_notch", "runout", "min_speed_hz",
/// "fallback_on_divergence", "compensating_at_start". Throws ConfigError.
std::unique_ptr<control::Controller> make_generalized_notch(ObjectReader& section,
                                                            const control::PidGains& pid,
                                                            const control::AxisArray& bias_A,
                                                            std::size_t axes, double dt_s);

}  // namespace ambd::config
