#include "daemon/config/rig_factory.hpp"

#include <stdexcept>

#include "control/plant/unbalance_step.hpp"
#include "daemon/rig/can_rig.hpp"
#include "daemon/rig/socketcan_link.hpp"
#include "daemon/rig/udp_can_link.hpp"

namespace ambd::daemon {

std::unique_ptr<can::CanLink> make_can_link(const CanLinkConfig& link, can::Variant variant) {
  try {
    switch (link.kind) {
      case CanLinkKind::kUdp:
        return std::make_unique<can::UdpCanLink>(link.udp);
      case CanLinkKind::kSocketCan:
        return can::open_socketcan_link(
            {.interface = link.interface,
             .fd = variant == can::Variant::kFd,
             .accept_ids = can::frames_sent_by(can::Node::kRig, variant),
             .send_buffer_bytes = 0});
    }
  } catch (const can::SocketCanSetupError& e) {
    // AF_CAN missing, no such interface, FD on a classic one: a start-up error (exit 2).
    throw config::ConfigError(std::string("rig.can.link: ") + e.what());
  } catch (const std::runtime_error& e) {
    throw config::ConfigError(std::string("rig.can.link: ") + e.what());
  }
  throw config::ConfigError("rig.can.link: unknown link kind");
}

BuiltRig make_rig(DaemonConfig& config, bool spin_for_loop_faults) {
  BuiltRig out;
  const double period_s = 1.0 / config.loop.rate_hz;
  if (config.rig.backend == RigBackend::kCan) {
    const CanSection& can = config.rig.can.value();
    CanRigConfig rig_config = can.rig;
    rig_config.period_s = period_s;
    rig_config.axes = config.plant->axes();
    out.base = std::make_unique<CanRig>(make_can_link(can.link, rig_config.variant), rig_config);
    out.design_plant = std::move(config.plant);
  } else {
    SimRigConfig sim_config;
    sim_config.delay_samples = config.computation_delay_samples;
    auto sim = std::make_unique<SimRig>(std::move(config.plant), period_s, sim_config);
    out.sim = sim.get();
    out.base = std::move(sim);
  }
  if (config.fault_injection_enabled && !config.faults.empty()) {
    out.faults = std::make_unique<FaultInjector>(config.faults, out.base->axes(), config.seed);
    plant::UnbalanceStep* unbalance =
        out.sim != nullptr ? dynamic_cast<plant::UnbalanceStep*>(&out.sim->plant()) : nullptr;
    out.fault_rig =
        std::make_unique<FaultRig>(*out.base, *out.faults, unbalance,
                                   FaultRigConfig{.spin_for_loop_faults = spin_for_loop_faults});
  }
  return out;
}

}  // namespace ambd::daemon
