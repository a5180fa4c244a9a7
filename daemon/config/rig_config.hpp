#pragma once
// The daemon config's "rig" section (docs/daemon.md, "The rig"): which backend, how the loop
// is paced, and for the CAN rig its link, protocol variant, bit rates, hold and timeouts, and
// the rig description (config/rigs/*.json: clearance, current limit, plausibility limits and
// the design plant the controller was designed on; a real rig has no sim plant to read them
// from). Start-up code: reads, validates (the bus-load refusal included), throws ConfigError.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "control/plant/plant.hpp"
#include "daemon/config/design_force.hpp"

#include "daemon/config/json_reader.hpp"
#include "daemon/rig/can_bus_load.hpp"
#include "daemon/rig/can_rig.hpp"
#include "daemon/rig/rig.hpp"
#include "daemon/rig/udp_can_link.hpp"

namespace ambd::daemon {

enum class RigBackend : std::uint8_t { kSim, kCan };
enum class CanLinkKind : std::uint8_t { kUdp, kSocketCan };

struct CanLinkConfig {
  CanLinkKind kind = CanLinkKind::kUdp;
  can::UdpLinkConfig udp{};
  std::string interface = "can0";  ///< SocketCAN
};

struct CanSection {
  CanLinkConfig link{};
  can::BusBitRates rates{};
  CanRigConfig rig{};  ///< variant, hold, timeouts, plausibility; axes and period from the loop
};

/// What a real rig's description says (config/rigs/*.json, "rig": {...}).
struct RigDescription {
  std::string file;
  double clearance_m = 0.0;
  double current_limit_A = 0.0;
};

struct RigConfig {
  RigBackend backend = RigBackend::kSim;
  Pacing pacing = Pacing::kTimer;
  std::optional<CanSection> can;
  std::optional<RigDescription> description;
};

/// The rig and the plant the daemon runs and designs on: the sim rig's plant (the config's
/// "plant"), or the CAN rig's design plant (its description's "design_plant"; a CAN config has
/// no "plant"). Clearance and current limit: the sim plant's parameters, or the description's.
struct RigAndPlant {
  RigConfig rig{};
  std::unique_ptr<plant::Plant> plant;
  double clearance_m = 0.0;
  double current_limit_A = 0.0;
  double accel_bound_m_per_s2 = 0.0;  ///< plausibility's default (rotor_accel_bound_m_per_s2)
  std::optional<DesignForce> design_force;
  bool takes_unbalance = false;  ///< the rig's rotor takes unbalance faults (the sim plant's)
};

/// Reads "rig" ({"backend": "sim" | "can", "pacing", "can": {...}, "description": file}) and
/// the plant. A CAN rig's frame set above can::kBusLoadLimit of its bus at control_rate_hz is
/// refused, naming the fastest rate that fits. Throws ConfigError with file:line.
[[nodiscard]] RigAndPlant read_rig_and_plant(config::ObjectReader& root, std::uint64_t seed,
                                             double control_rate_hz);

}  // namespace ambd::daemon
