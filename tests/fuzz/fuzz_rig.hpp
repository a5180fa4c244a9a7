#pragma once
// What the fuzz targets share: the daemon's own config (config/ambd_compound.json: the plant
// and a controller with harmonic compensation, so every operator command is a valid one
// somewhere), loaded once, as `ambd run` loads it.
#include <string>

#include "daemon/config/daemon_config.hpp"

namespace ambd::fuzz {

/// The shipped compound config, loaded once (the fuzzer's first input pays for it).
inline daemon::DaemonConfig& shipped_config() {
  static daemon::DaemonConfig config =
      daemon::load_daemon_config(std::string(AMBD_SOURCE_DIR) + "/config/ambd_compound.json");
  return config;
}

}  // namespace ambd::fuzz
