#include "daemon/config/rig_config.hpp"

#include <cmath>

#include "control/plant/unbalance_step.hpp"
#include "daemon/config/plant_factory.hpp"
#include "daemon/config/supervisor_config.hpp"

namespace ambd::daemon {
namespace {

using config::ObjectReader;
using config::Range;

std::string percent(double share) {
  return config::format_number(std::round(share * 1000.0) / 10.0) + " %";
}

can::UdpEndpoint read_endpoint(ObjectReader& udp, const char* host_key, const char* port_key,
                               const char* default_host, long default_port) {
  can::UdpEndpoint e;
  e.host = udp.string(host_key, default_host);
  e.port = static_cast<std::uint16_t>(udp.integer(port_key, default_port, 0, 65535));
  return e;
}

CanSection read_can_section(ObjectReader& rig, double control_rate_hz) {
  CanSection c;
  ObjectReader cs = rig.object("can");
  const std::string link = cs.choice("link", {"udp", "socketcan"});
  c.link.kind = link == "udp" ? CanLinkKind::kUdp : CanLinkKind::kSocketCan;
  if (c.link.kind == CanLinkKind::kUdp) {
    ObjectReader udp = cs.object("udp");
    c.link.udp.local = read_endpoint(udp, "local_address", "local_port", "127.0.0.1", 0);
    c.link.udp.peer = read_endpoint(udp, "peer_address", "peer_port", "127.0.0.1", 0);
    if (c.link.udp.peer.port == 0) udp.fail("peer_port", "must be 1..65535 (the rig's port)");
    udp.finish();
  } else {
    ObjectReader sc = cs.object("socketcan");
    c.link.interface = sc.string("interface", "can0");
    if (c.link.interface.empty() || c.link.interface.size() > 15) {
      sc.fail("interface", "must be a network interface name of 1..15 characters");
    }
    sc.finish();
  }
  const std::string variant = cs.choice("variant", {"classic", "fd"});
  c.rig.variant = variant == "fd" ? can::Variant::kFd : can::Variant::kClassic;
  c.rates.nominal_bps = cs.number("nominal_bps", 1e6, Range{1e4, 1e6});
  c.rates.data_bps = c.rig.variant == can::Variant::kFd
                         ? cs.number("data_bps", 5e6, Range{1e6, 1.2e7})
                         : c.rates.nominal_bps;
  if (c.rig.variant == can::Variant::kClassic && cs.has("data_bps")) {
    cs.fail("data_bps", "is for CAN FD only (variant \"fd\")");
  }
  if (c.rig.variant == can::Variant::kFd && c.rates.data_bps < c.rates.nominal_bps) {
    cs.fail("data_bps", "must be at least nominal_bps");
  }
  c.rig.hold_periods = static_cast<std::uint32_t>(cs.integer("hold_periods", 2, 0, 100));
  c.rig.max_lost_frames =
      static_cast<std::uint32_t>(cs.integer("max_lost_frames", c.rig.max_lost_frames, 0, 12));
  c.rig.heartbeat_timeout_s = cs.number("heartbeat_timeout_s", 0.05, Range{0.011, 10.0});
  c.rig.configure_timeout_s = cs.number("configure_timeout_s", 1.0, Range{0.01, 60.0});
  c.rig.period_s = 1.0 / control_rate_hz;
  cs.finish();
  return c;
}

}  // namespace

RigAndPlant read_rig_and_plant(ObjectReader& root, std::uint64_t seed, double control_rate_hz) {
  RigAndPlant out;
  const double period_s = 1.0 / control_rate_hz;
  if (root.has("rig") && root.value().at("rig").is_string()) {
    root.fail("rig", "is now an object: {\"backend\": \"" +
                         root.value().at("rig").get<std::string>() + "\"} (docs/daemon.md)");
  }
  ObjectReader rig = root.object_or_empty("rig");
  const std::string backend = rig.choice("backend", {"sim", "can"}, "sim");
  out.rig.backend = backend == "can" ? RigBackend::kCan : RigBackend::kSim;
  // A CAN rig is clocked by its sensor frames by default: see docs/daemon.md, "Pacing".
  const std::string pacing =
      rig.choice("pacing", {"timer", "rig"}, backend == "can" ? "rig" : "timer");
  out.rig.pacing = pacing == "rig" ? Pacing::kRig : Pacing::kTimer;

  if (out.rig.backend == RigBackend::kSim) {
    if (out.rig.pacing == Pacing::kRig) {
      rig.fail("pacing", "\"rig\" needs a rig with a sample stream of its own (backend \"can\")");
    }
    rig.finish();
    ObjectReader plant_section = root.object("plant");
    out.plant = make_plant(plant_section, nullptr, seed, period_s);
    out.clearance_m = plant_param(plant_section, "clearance");
    out.current_limit_A = plant_param(plant_section, "current_limit");
    out.design_force = design_force(plant_section);
    out.accel_bound_m_per_s2 = config::rotor_accel_bound_m_per_s2(plant_section);
    out.takes_unbalance = dynamic_cast<const plant::UnbalanceStep*>(out.plant.get()) != nullptr;
    return out;
  }

  if (root.has("plant")) {
    root.fail("plant",
              "a CAN rig has no sim plant: its design plant is its description's "
              "design_plant (rig.description)");
  }
  CanSection cs = read_can_section(rig, control_rate_hz);
  ObjectReader description = rig.object_or_file("description", "rig");
  RigDescription d;
  d.file = description.source().name;
  d.clearance_m = description.number("clearance_m", Range{1e-6, 0.01});
  d.current_limit_A = description.number("current_limit_A", Range{0.01, 30.0});
  cs.rig.max_displacement_rate_m_per_s =
      description.number("max_displacement_rate_m_per_s", Range{1e-3, 100.0});
  cs.rig.max_speed_rate_hz_per_s = description.number("max_speed_rate_hz_per_s", Range{0.01, 1e5});
  ObjectReader plant_section = description.object("design_plant");
  out.plant = make_plant(plant_section, nullptr, seed, period_s);
  out.design_force = design_force(plant_section);
  out.accel_bound_m_per_s2 = config::rotor_accel_bound_m_per_s2(plant_section);
  if (description.has("derivation")) (void)description.raw("derivation");  // for the reader
  description.finish();
  out.clearance_m = d.clearance_m;
  out.current_limit_A = d.current_limit_A;
  out.takes_unbalance = false;  // a real rotor's unbalance is not ours to step
  cs.rig.axes = out.plant->axes();

  const can::BusLoadCheck load =
      can::check_bus_load(cs.rig.variant, cs.rig.axes, control_rate_hz, cs.rates);
  if (!load.fits) {
    root.fail("control_rate_hz",
              config::format_number(control_rate_hz) + " Hz takes " + percent(load.load) +
                  " of the " + (cs.rig.variant == can::Variant::kFd ? "CAN FD" : "classic CAN") +
                  " bus (" + std::to_string(cs.rig.axes) + " axes, worst-case bit stuffing), " +
                  "above the " + percent(can::kBusLoadLimit) + " limit: at most " +
                  std::to_string(static_cast<long>(std::floor(load.fastest_rate_hz))) +
                  " Hz fits (docs/rig-protocol.md, \"Bus load\")");
  }
  rig.finish();
  out.rig.can = std::move(cs);
  out.rig.description = std::move(d);
  return out;
}

}  // namespace ambd::daemon
