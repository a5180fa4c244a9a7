#pragma once
// amb-rig-sim's bus faults as they are written: a schedule file ({"faults": [{"at_s": 1.0,
// "kind": "drop", "periods": 2}, ...]}, at_s from the emulator's start) and the control
// datagrams a test sends while it runs (one fault object each, started at once). Keys:
// kind (bus_faults.hpp's names), periods, delay_s, jump_m, flood_frames, flood_id. Errors name
// the file (or "control datagram"), the line and the key.
#include <string>
#include <vector>

#include "daemon/config/json_reader.hpp"
#include "daemon/rigsim/bus_faults.hpp"

namespace ambd::rigsim {

struct ScheduledFault {
  double at_s = 0.0;
  BusFault fault{};
};

/// Reads one fault object (at_s is read by the schedule, not here); finishes the reader.
[[nodiscard]] BusFault read_bus_fault(config::ObjectReader& reader);
/// The schedule file, sorted by at_s. Throws config::ConfigError.
[[nodiscard]] std::vector<ScheduledFault> load_fault_schedule(const std::string& path);
/// One control datagram's text. Throws config::ConfigError.
[[nodiscard]] BusFault parse_control_datagram(const std::string& text);

}  // namespace ambd::rigsim
