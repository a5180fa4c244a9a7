#pragma once
// amb-rig-sim's process: the plant file, the link, the real-time loop on absolute deadlines
// (clock_nanosleep), faults from a schedule file and the control port, and the JSON summary
// when SIGTERM or SIGINT ends it.
#include <cstdint>
#include <optional>
#include <string>

#include "daemon/rig/udp_can_link.hpp"
#include "daemon/rigsim/rig_emulator.hpp"

namespace ambd::rigsim {

struct RigSimOptions {
  std::string plant_path;  ///< a plant parameter file (config/plants/*.json)
  EmulatorConfig emulator{};
  daemon::can::UdpLinkConfig link{};
  std::optional<daemon::can::UdpEndpoint> control;
  std::string fault_schedule_path;  ///< empty: none
  std::string report_path;          ///< empty: the summary to stdout only
  std::uint64_t seed = 1;           ///< the plant's noise
};

/// "127.0.0.1:20000" -> endpoint; throws std::invalid_argument naming option and text.
[[nodiscard]] daemon::can::UdpEndpoint parse_endpoint(const std::string& option,
                                                      const std::string& text);

/// Runs until SIGTERM or SIGINT; returns the exit code (0; 2 for a config that cannot be used,
/// with its error on stderr).
int run_rig_sim(const RigSimOptions& options);

}  // namespace ambd::rigsim
