#pragma once
// The rig firmware on the far side of the protocol, one control period at a time: it
// samples the built-in plant (the sim rig, daemon/rig/sim_rig.hpp), sends the rig's frames
// (samples every period, currents every 5 ms, status every 10 ms, the emergency frame on the
// event and every 10 ms while safe), takes ambd's commands through the receiver's checks, runs
// the firmware's state machine (rig_firmware.hpp) and applies the command to the plant: the
// coils only while Active, so in Safe the rotor drops on its touchdown bearings (the plant's
// model) and the motor's drive is off.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "control/plant/plant.hpp"
#include "daemon/rig/can_receiver.hpp"
#include "daemon/rig/can_transmitter.hpp"
#include "daemon/rig/sim_rig.hpp"
#include "daemon/rigsim/bus_faults.hpp"
#include "daemon/rigsim/rig_firmware.hpp"

namespace ambd::rigsim {

struct EmulatorConfig {
  daemon::can::Variant variant = daemon::can::Variant::kFd;
  double rate_hz = 4000.0;
  FirmwareConfig firmware{};
  double bus_voltage_v = 48.0;       ///< what the status frame reports (the emulated supply)
  double coil_temperature_c = 25.0;  ///< likewise
  /// An imposed rotor speed (a rotor spun by a drive ambd does not command); nullopt: the
  /// motor follows the command's speed setpoint (at motor_accel_hz_per_s; 0: at once).
  std::optional<double> speed_hz;
  double motor_accel_hz_per_s = 0.0;
};

class RigEmulator {
 public:
  /// Throws std::invalid_argument for a bad config (start-up).
  RigEmulator(std::unique_ptr<plant::Plant> plant, const EmulatorConfig& config,
              BusFaultStage& bus);

  /// Control period number `period`, run at now_ns (CLOCK_MONOTONIC).
  void run_period(std::uint64_t period, std::int64_t now_ns);

  [[nodiscard]] const RigFirmware& firmware() const noexcept { return firmware_; }
  [[nodiscard]] const daemon::can::FrameReceiver& receiver() const noexcept { return receiver_; }
  [[nodiscard]] std::size_t axes() const noexcept { return rig_.axes(); }
  /// frames sent (by frame name), received (by verdict), drops, dead-man events, time in each
  /// state, touchdowns, the link's and the faults' counters.
  [[nodiscard]] nlohmann::ordered_json summary() const;

 private:
  void send_frame(const daemon::can::FrameLayout& layout, std::int64_t now_ns);

  EmulatorConfig config_;
  BusFaultStage& bus_;
  daemon::SimRig rig_;
  RigFirmware firmware_;
  daemon::can::FrameTransmitter transmitter_;
  daemon::can::FrameReceiver receiver_;
  std::uint32_t command_id_ = 0;  // the frame whose acceptance is a valid command
  std::int64_t period_ns_ = 0;
  daemon::can::FieldValues values_{};
  // Cycle frames: when each of the transmitter's frames is next due (period-schedule time).
  std::array<std::int64_t, 8> next_due_ns_{};
  std::int64_t next_emergency_ns_ = 0;
  std::array<std::uint64_t, 8> sent_{};  // by the transmitter's frame index
  std::uint64_t periods_ = 0;
  std::uint64_t unencodable_periods_ = 0;
};

}  // namespace ambd::rigsim
