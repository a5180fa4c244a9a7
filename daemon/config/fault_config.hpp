#pragma once
// Reads a fault list (a scenario's "faults", the daemon config's fault_injection.faults):
// [{"t_s", "duration_s", "component", "axis", "kind", params...}], strict (docs/scenario.md,
// "Faults"). Every fault is checked with fault_problem(); errors name the file, line and key.
#include <span>
#include <string>
#include <vector>

#include "daemon/config/json_reader.hpp"
#include "daemon/rig/fault_spec.hpp"

namespace ambd::config {

/// axis_names: the plant's, for "axis"; end_s: the latest t_s allowed (a scenario's duration).
/// unbalance_ok: the plant can step its unbalance (plant::UnbalanceStep).
std::vector<daemon::FaultSpec> read_faults(const ArrayReader& faults,
                                           std::span<const std::string> axis_names, double end_s,
                                           bool unbalance_ok);

}  // namespace ambd::config
