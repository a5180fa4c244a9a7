#include "daemon/rigsim/rig_emulator.hpp"

#include <cmath>
#include <stdexcept>

#include "daemon/rig/can_fields.hpp"

namespace ambd::rigsim {

namespace can = daemon::can;

namespace {
constexpr std::int64_t kMsNs = 1'000'000;
constexpr std::int64_t kEmergencyCycleNs = 10 * kMsNs;  // the DBC's GenMsgCycleTime of 0x080/0x090

can::ReceiverConfig command_receiver(const EmulatorConfig& c, std::size_t axes) {
  can::ReceiverConfig r;
  r.variant = c.variant;
  r.from = can::Node::kAmbd;
  r.axes = axes;
  r.control_period_s = 1.0 / c.rate_hz;
  // Commands carry neither displacement nor rotor speed: the plausibility bounds do not apply
  // (the receiver needs them positive).
  r.max_displacement_rate_m_per_s = 1.0;
  r.max_speed_rate_hz_per_s = 1.0;
  return r;
}

double checked_rate(double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz) || rate_hz > 100'000.0) {
    throw std::invalid_argument("control rate must be in (0, 100000] Hz");
  }
  return rate_hz;
}

daemon::SimRigConfig sim_rig_config(const EmulatorConfig& c) {
  daemon::SimRigConfig s;
  s.motor_accel_hz_per_s = c.motor_accel_hz_per_s;
  return s;
}
}  // namespace

RigEmulator::RigEmulator(std::unique_ptr<plant::Plant> plant, const EmulatorConfig& config,
                         BusFaultStage& bus)
    : config_(config),
      bus_(bus),
      rig_(std::move(plant), 1.0 / checked_rate(config.rate_hz), sim_rig_config(config)),
      firmware_(config.firmware),
      transmitter_(config.variant, can::Node::kRig, rig_.axes()),
      receiver_(command_receiver(config, rig_.axes())),
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / config.rate_hz))) {
  for (const can::FrameLayout& layout : can::all_layouts()) {
    if (layout.frame.variant == config.variant && layout.frame.sender == can::Node::kAmbd &&
        layout.frame.min_axes == 1) {
      command_id_ = layout.frame.id;  // AmbdCommandA / FdAmbdCommand: axes 1-2 and CoilsEnable
      break;
    }
  }
  if (config.speed_hz) rig_.impose_speed_hz(*config.speed_hz);
  values_[can::index(can::Field::kDeadManTimeout)] =
      1e-9 * static_cast<double>(config.firmware.dead_man_ns);
  values_[can::index(can::Field::kBusVoltage)] = config.bus_voltage_v;
  values_[can::index(can::Field::kCoilTemperature)] = config.coil_temperature_c;
  values_[can::index(can::Field::kReason)] = 1.0;  // DeadMan: the one reason this rig goes safe
  values_[can::index(can::Field::kCoilsOff)] = 1.0;
}

void RigEmulator::send_frame(const can::FrameLayout& layout, std::int64_t now_ns) {
  const auto frames = transmitter_.frames();
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (frames[f] != &layout) continue;
    can::CanFrame frame;
    if (!transmitter_.encode(layout, values_, frame)) return;
    bus_.send(frame, false, now_ns);
    ++sent_[f];
  }
}

void RigEmulator::run_period(std::uint64_t period, std::int64_t now_ns) {
  ++periods_;
  bus_.begin_period(period, now_ns);
  const auto schedule_ns = static_cast<std::int64_t>(period) * period_ns_;

  // ambd's commands first, so this period's status and coils follow them.
  can::ReceivedFrame received;
  while (bus_.receive(received) == can::LinkStatus::kOk) {
    const can::Verdict verdict = receiver_.receive(received.frame);
    if (can::accepted(verdict) && received.frame.id == command_id_) {
      firmware_.on_valid_command(now_ns,
                                 receiver_.values()[can::index(can::Field::kCoilsEnable)] >= 0.5);
    }
  }
  const bool went_safe = firmware_.tick(now_ns);

  // The sample at the period's start, then the cycle and event frames.
  daemon::RigSample sample;
  (void)rig_.read(sample);
  can::put_measurement(sample.measurement, values_);
  values_[can::index(can::Field::kState)] = static_cast<double>(firmware_.state());
  std::array<can::CanFrame, can::kMaxFramesPerPeriod> frames;
  const std::size_t n = transmitter_.encode_period(values_, frames);
  if (n == 0) ++unencodable_periods_;  // a reading past the sensor's range: nothing sent
  for (std::size_t f = 0; f < n; ++f) bus_.send(frames[f], true, now_ns);
  const auto layouts = transmitter_.frames();
  for (std::size_t f = 0; f < layouts.size(); ++f) {
    const can::FrameSpec& spec = layouts[f]->frame;
    if (spec.schedule == can::Schedule::kControlPeriod) {
      if (n > 0) ++sent_[f];
    } else if (spec.schedule == can::Schedule::kCycle && schedule_ns >= next_due_ns_[f]) {
      next_due_ns_[f] = schedule_ns + spec.cycle_time_ms * kMsNs;
      send_frame(*layouts[f], now_ns);
    } else if (spec.schedule == can::Schedule::kEvent &&
               firmware_.state() == FirmwareState::kSafe &&
               (went_safe || now_ns >= next_emergency_ns_)) {
      next_emergency_ns_ = now_ns + kEmergencyCycleNs;
      send_frame(*layouts[f], now_ns);
    }
  }

  // The amplifiers and the drive: on only while Active.
  daemon::RigCommand command = can::command_from(receiver_.values());
  if (!firmware_.coils_allowed()) command.coils_on = false;
  if (firmware_.state() == FirmwareState::kSafe || firmware_.state() == FirmwareState::kInit) {
    command.speed_setpoint_hz = 0.0;
  }
  (void)rig_.write(command);
  bus_.end_period(now_ns);
}

nlohmann::ordered_json RigEmulator::summary() const {
  nlohmann::ordered_json j;
  j["variant"] = config_.variant == can::Variant::kFd ? "fd" : "classic";
  j["rate_hz"] = config_.rate_hz;
  j["axes"] = rig_.axes();
  j["dead_man_ms"] = config_.firmware.dead_man_ns / kMsNs;
  j["periods"] = periods_;
  j["state"] = state_name(firmware_.state());
  nlohmann::ordered_json sent = nlohmann::ordered_json::object();
  const auto layouts = transmitter_.frames();
  for (std::size_t f = 0; f < layouts.size(); ++f) sent[layouts[f]->frame.name] = sent_[f];
  j["frames_sent"] = sent;
  j["unencodable_periods"] = unencodable_periods_;
  nlohmann::ordered_json received = nlohmann::ordered_json::object();
  for (std::size_t v = 0; v < can::kVerdictCount; ++v) {
    const auto verdict = static_cast<can::Verdict>(v);
    received[can::verdict_name(verdict)] = receiver_.count(verdict);
  }
  j["frames_received"] = received;
  j["lost_frames"] = receiver_.lost_frames();
  j["dead_man_events"] = firmware_.dead_man_events();
  j["drops"] = firmware_.drops();
  j["reactivations"] = firmware_.reactivations();
  j["touchdowns"] = rig_.plant().touchdowns();
  nlohmann::ordered_json time_in = nlohmann::ordered_json::object();
  for (std::size_t s = 0; s < kFirmwareStateCount; ++s) {
    const auto state = static_cast<FirmwareState>(s);
    time_in[state_name(state)] = 1e-9 * static_cast<double>(firmware_.time_in_ns(state));
  }
  j["time_in_state_s"] = time_in;
  const can::LinkHealth h = bus_.link_health();
  j["link"] = {{"frames_sent", h.frames_sent},       {"frames_received", h.frames_received},
               {"send_busy", h.send_busy},           {"send_errors", h.send_errors},
               {"receive_errors", h.receive_errors}, {"malformed", h.malformed}};
  nlohmann::ordered_json faults = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < kBusFaultKindCount; ++k) {
    const BusFaultCounts& c = bus_.counts();
    if (c.started[k] == 0) continue;
    faults[fault_name(static_cast<BusFaultKind>(k))] = {{"started", c.started[k]},
                                                        {"frames_affected", c.frames_affected[k]}};
  }
  j["faults"] = faults;
  j["link_reopen_failures"] = bus_.counts().link_reopen_failures;
  return j;
}

}  // namespace ambd::rigsim
