#pragma once
// The daemon's config file (`ambd run --config FILE`, `ambd check-config FILE`; keys in
// docs/daemon.md). Loading it builds and validates everything the daemon will run -- plant,
// controller, supervisor config, loop config -- so a config that loads is one the daemon can
// start with, and nothing is energised before it has loaded.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/controllers/controller.hpp"
#include "control/plant/plant.hpp"
#include "daemon/config/design_force.hpp"
#include "daemon/config/records_config.hpp"
#include "daemon/config/rig_config.hpp"
#include "daemon/config/web_config.hpp"
#include "daemon/rig/fault_spec.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "supervisor/config.hpp"

namespace ambd::daemon {

/// The default config path, relative to the working directory (the repository root in a
/// checkout; the package's unit passes --config /etc/ambd/ambd.json).
inline constexpr const char* kDefaultConfigFile = "config/ambd.json";

struct DaemonConfig {
  std::string file;
  std::uint64_t seed = 1;
  /// The sim rig's computation delay [periods] (a scenario's computation_delay_samples): the
  /// command computed from sample k acts from sample k + 1 + this. Default 1, what the shipped
  /// controllers and theta schedules are designed for.
  int computation_delay_samples = 1;
  LoopConfig loop{};
  /// The rig section: backend, pacing, the CAN rig's link and protocol (rig_config.hpp).
  RigConfig rig{};
  /// The sim rig's plant, or the CAN rig's design plant (its description's): what the
  /// controller, the gain validation, scripts and commands are checked against.
  std::unique_ptr<plant::Plant> plant;
  std::unique_ptr<control::Controller> controller;
  supervisor::SupervisorConfig supervisor{};
  std::optional<double> duration_s;  ///< stop (land, then exit) after this long
  /// "fault_injection": the faults are always validated, injected only when enabled (t_s on
  /// the loop clock from the start).
  bool fault_injection_enabled = false;
  std::vector<FaultSpec> faults;
  RecordsConfig records{};  ///< event log, counters, trip captures (records.hpp)
  WebConfig web{};          ///< the operator's HTTP API (web/)
  /// The design plant's force constants (the stream's force estimate); none for model B.
  std::optional<DesignForce> design_force;
};

/// Reads and validates path. Throws config::ConfigError "file:line: /pointer/key: rule" on
/// anything wrong, unknown keys included. With effective, writes there the config as it was
/// read, every default filled in and the controller and supervisor sections inline (`ambd
/// config --effective`): a config that loads to this one.
[[nodiscard]] DaemonConfig load_daemon_config(const std::string& path,
                                              nlohmann::ordered_json* effective = nullptr);

}  // namespace ambd::daemon
