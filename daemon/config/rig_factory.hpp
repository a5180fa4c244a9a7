#pragma once
// The one place rigs are built from a config (docs/daemon.md, "The rig"): the sim rig on the
// config's plant, or the CAN rig over its link; then fault injection around either (the same
// faults on the CAN path; unbalance steps only where a plant takes them). Start-up code: it
// opens sockets and may throw (ConfigError for a link that cannot be opened, naming it).
#include <memory>

#include "daemon/config/daemon_config.hpp"
#include "daemon/rig/can_link.hpp"
#include "daemon/rig/fault_injector.hpp"
#include "daemon/rig/fault_rig.hpp"
#include "daemon/rig/sim_rig.hpp"

namespace ambd::daemon {

/// The rig the loop drives, and the parts behind it.
struct BuiltRig {
  std::unique_ptr<Rig> base;  ///< the SimRig or the CanRig
  SimRig* sim = nullptr;      ///< base, if it is the sim rig
  /// The CAN rig's design plant (the config's plant, kept: what commands and parameter changes
  /// are checked against); null for the sim rig, whose plant is sim->plant().
  std::unique_ptr<plant::Plant> design_plant;
  std::unique_ptr<FaultInjector> faults;
  std::unique_ptr<FaultRig> fault_rig;  ///< around base, when fault injection is enabled

  /// The outermost rig: the fault rig if any, else base.
  [[nodiscard]] Rig& rig() noexcept { return fault_rig ? static_cast<Rig&>(*fault_rig) : *base; }
  /// The plant the daemon designs and validates on.
  [[nodiscard]] const plant::Plant& plant() const noexcept {
    return sim != nullptr ? sim->plant() : *design_plant;
  }
};

/// The CAN link the config names: the UDP tunnel, or SocketCAN on its interface. Throws
/// config::ConfigError naming the link and the reason it could not be opened.
[[nodiscard]] std::unique_ptr<can::CanLink> make_can_link(const CanLinkConfig& link,
                                                          can::Variant variant);

/// Takes config.plant. spin_for_loop_faults: FaultRigConfig's (ambd run: true).
[[nodiscard]] BuiltRig make_rig(DaemonConfig& config, bool spin_for_loop_faults);

}  // namespace ambd::daemon
