#pragma once
// Builds a radial controller from its config section. The same schema serves scenarios and
// the daemon's config (docs/controller.md).
#include <cstddef>
#include <memory>

#include "control/controllers/controller.hpp"
#include "daemon/config/json_reader.hpp"

namespace ambd::config {

/// section: {"kind": "pid", "pid": {...}} (see docs/controller.md). Throws ConfigError.
std::unique_ptr<control::Controller> make_controller(ObjectReader& section, std::size_t axes,
                                                     double control_period_s);

/// The "controller" key of a daemon config or scenario: a section, or the path of a file
/// holding one.
std::unique_ptr<control::Controller> read_controller_value(ObjectReader& root, std::size_t axes,
                                                           double control_period_s);

}  // namespace ambd::config
