#pragma once
// The sim rig: the built-in plant behind the Rig interface, stepped once per control period
// (with its own sub-steps). read() samples the sensors; write() holds the command over the
// next period and advances the plant by it. With delay_samples = 0 the command computed from
// sample k acts between samples k and k+1 (a rig that samples at the period start); each
// further sample of delay holds it back one period more (the scenario's
// computation_delay_samples).
//
// Coils: an axis is energised iff the command's coils_on and its axis_coils_on; a plant that
// is a plant::CoilSwitch (models A and C) then also loses that axis's bias, so a de-energised
// axis has no magnetic force at all.
//
// The motor: the speed follows the command's setpoint with an acceleration limit (or, for a
// scenario's speed profile, an imposed speed). Faults: a FaultRig around this one
// (daemon/rig/fault_rig.hpp), on this rig's clock, the plant's time; its unbalance steps go to
// the plant (a plant::UnbalanceStep).
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "control/plant/coil_switch.hpp"
#include "control/plant/plant.hpp"
#include "daemon/rig/rig.hpp"

namespace ambd::daemon {

struct SimRigConfig {
  int delay_samples = 0;            ///< computation delay [periods], 0..16
  double motor_accel_hz_per_s = 0;  ///< |d speed / dt| of the sim motor; 0: follows at once
};

class SimRig final : public Rig {
 public:
  /// Throws std::invalid_argument for a bad period or config.
  SimRig(std::unique_ptr<plant::Plant> plant, double period_s, const SimRigConfig& config = {});

  [[nodiscard]] std::size_t axes() const noexcept override { return plant_->axes(); }
  RigStatus read(RigSample& sample) noexcept override;
  RigStatus write(const RigCommand& command) noexcept override;
  [[nodiscard]] RigHealth health() const noexcept override { return health_; }
  [[nodiscard]] const char* backend() const noexcept override { return "sim"; }
  /// The plant's simulated time: one period per write().
  [[nodiscard]] double time_s() const noexcept override { return plant_->time_s(); }
  /// The plant is stepped by the loop's writes: a late period is late for it too.
  [[nodiscard]] bool requires_realtime() const noexcept override { return false; }

  /// Real-time safe: impose the rotor speed (a scenario's speed profile); nullopt: the motor
  /// follows the command's setpoint again.
  void impose_speed_hz(std::optional<double> speed_hz) noexcept { imposed_speed_hz_ = speed_hz; }

  [[nodiscard]] const plant::Plant& plant() const noexcept { return *plant_; }
  [[nodiscard]] plant::Plant& plant() noexcept { return *plant_; }
  [[nodiscard]] double motor_speed_hz() const noexcept { return motor_speed_hz_; }
  /// The current references the coils got in the last write (after delay and faults).
  [[nodiscard]] const control::AxisArray& applied_A() const noexcept { return applied_A_; }

 private:
  std::unique_ptr<plant::Plant> plant_;
  double period_s_;
  SimRigConfig config_;
  plant::CoilSwitch* coil_switch_ = nullptr;  // the plant, if its coils carry the bias
  std::optional<double> imposed_speed_hz_;
  double motor_speed_hz_ = 0.0;
  std::vector<control::AxisArray> delay_line_;  // slot next_ holds the command due now
  std::size_t next_ = 0;
  control::AxisArray applied_A_{};
  std::uint64_t seq_ = 0;
  RigHealth health_{};
  // The plant's truth signals, read into signals_ each sample; force_index_[a] is axis a's
  // "f_<axis>" in them (signals_.size(): the plant has none).
  std::vector<double> signals_;
  std::array<std::size_t, control::kMaxAxes> force_index_{};
};

}  // namespace ambd::daemon
