#pragma once
// The one interface the real-time loop drives hardware through. Backends: the sim rig (the
// built-in plant, daemon/rig/sim_rig.hpp) and, later, the CAN rig; the fault rig
// (daemon/rig/fault_rig.hpp) wraps either. Every method is called from the RT thread once per
// period and must be real-time safe.
#include <array>
#include <cstddef>
#include <cstdint>

#include "control/dsp/axes.hpp"

namespace ambd::daemon {

/// What a rig call achieved (after ros2_control's return_type): kOk; kError, a transient
/// failure the loop counts and reports (the sample is treated as stale); kDeactivate, the rig
/// has shut itself off (coils open) and will not come back without a restart.
enum class RigStatus : std::uint8_t { kOk, kError, kDeactivate };

/// One sample as the rig delivers it.
struct RigSample {
  std::uint64_t seq = 0;  ///< advances by one per fresh sample; repeated -> stale
  control::Measurement measurement{};
  bool flagged_stale = false;  ///< the rig itself says this sample is stale or corrupt
  /// The bearing force on the housing [N] per axis as the rig knows it for certain: the sim
  /// rig's plant truth (its "f_<axis>" signals). A real rig has none (has_plant_force false);
  /// the telemetry stream then shows only the design estimate k_x x + k_i i.
  control::AxisArray plant_force_N{};
  bool has_plant_force = false;
};

/// What the loop commands each period.
struct RigCommand {
  control::AxisArray current_ref_A{};  ///< finite, within the limiter's bounds
  bool coils_on = false;               ///< false: the amplifiers are disabled, whatever the refs
  /// Per axis, with coils_on: false disables that axis's amplifiers (no bias, no control
  /// current), e.g. an axis whose displacement sensor failed. Axis a is energised iff
  /// coils_on && axis_coils_on[a].
  std::array<bool, control::kMaxAxes> axis_coils_on{true, true, true, true};
  double speed_setpoint_hz = 0.0;  ///< for the drive
};

struct RigHealth {
  bool ok = true;
  std::uint64_t reads = 0;
  std::uint64_t writes = 0;
  std::uint64_t errors = 0;
};

class Rig {
 public:
  virtual ~Rig() = default;
  [[nodiscard]] virtual std::size_t axes() const noexcept = 0;
  /// Real-time safe: the newest sample.
  virtual RigStatus read(RigSample& sample) noexcept = 0;
  /// Real-time safe: applies the command until the next write.
  virtual RigStatus write(const RigCommand& command) noexcept = 0;
  [[nodiscard]] virtual RigHealth health() const noexcept = 0;
  /// "sim", "can": for logs and status.
  [[nodiscard]] virtual const char* backend() const noexcept = 0;
  /// The rig's own clock [s], from 0 when it was opened: the sim rig's simulated plant time, a
  /// hardware rig's time since it started. Fault schedules (FaultSpec::t_s) run on it.
  [[nodiscard]] virtual double time_s() const noexcept = 0;
};

}  // namespace ambd::daemon
