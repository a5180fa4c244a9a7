#pragma once
// The one interface the real-time loop drives hardware through. Backends: the sim rig (the
// built-in plant, daemon/rig/sim_rig.hpp) and the CAN rig (daemon/rig/can_rig.hpp, over a
// CanLink); the fault rig (daemon/rig/fault_rig.hpp) wraps either. The lifecycle follows
// ros2_control's hardware_interface: configure() once at start-up (off the RT thread: it may
// block, e.g. to find the rig on its bus), activate() on the RT thread before its first period,
// deactivate() on the RT thread after its last one. Every other method is called from the RT
// thread once per period and must be real-time safe.
#include <array>
#include <cstddef>
#include <cstdint>

#include "control/dsp/axes.hpp"

namespace ambd::daemon {

/// What a rig call achieved (after ros2_control's return_type): kOk; kNoNewSample (read only),
/// no fresh sample has come since the last read and the rig hands back the last one, held
/// (RigSample::age_periods): not an error, the loop holds its command; kError, a transient
/// failure the loop counts and reports (the sample is treated as stale); kDeactivate, the rig
/// has shut itself off (coils open) and will not come back without a restart.
enum class RigStatus : std::uint8_t { kOk, kNoNewSample, kError, kDeactivate };

/// How the loop's periods are clocked (docs/daemon.md, "Pacing"): by its own timer
/// (clock_nanosleep on absolute deadlines), or by the rig's sensor frames (Rig::wait_for_sample
/// with a deadline), so that the rig's sampling clock and the loop's do not beat.
enum class Pacing : std::uint8_t { kTimer, kRig };

/// One sample as the rig delivers it.
struct RigSample {
  std::uint64_t seq = 0;  ///< advances by one per fresh sample; repeated -> stale
  control::Measurement measurement{};
  bool flagged_stale = false;  ///< the rig itself says this sample is stale or corrupt
  /// When the sample was taken, on the rig's clock (Rig::time_s()): the sim rig's plant time,
  /// the CAN rig's receive time of its newest sensor frame.
  double time_s = 0.0;
  /// Reads since this sample was fresh: 0 fresh, n held for n reads (RigStatus::kNoNewSample).
  std::uint32_t age_periods = 0;
  /// Per axis: the rig's amplifier reports a fault (the CAN rig's status frame, AmpFault<n>).
  std::array<bool, control::kMaxAxes> amp_fault{};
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

/// The verdicts a frame-based rig counts (can::Verdict's order: ok, missing, repeated,
/// wrong_sequence, corrupt, out_of_range, implausible, unknown).
inline constexpr std::size_t kRigFrameVerdicts = 8;

struct RigHealth {
  bool ok = true;
  std::uint64_t reads = 0;
  std::uint64_t writes = 0;
  std::uint64_t errors = 0;
  // A frame-based rig's counters (the CAN rig; zero for the sim rig).
  std::array<std::uint64_t, kRigFrameVerdicts> frame_verdicts{};  ///< every frame received
  std::uint64_t frames_lost = 0;         ///< in the gaps the sequence counters showed
  std::uint64_t held_reads = 0;          ///< reads that handed back the last sample (kNoNewSample)
  std::uint64_t stale_reads = 0;         ///< reads past the hold: flagged stale
  std::uint64_t heartbeat_timeouts = 0;  ///< the rig's status frame stopped (a rig fault)
  std::uint64_t emergencies = 0;         ///< emergency frames taken (the rig went safe)
  std::uint64_t send_failures = 0;       ///< command frames the link did not take
  std::uint64_t unencodable_commands = 0;
  std::uint8_t rig_state = 0;         ///< the rig's last reported State (0 Init .. 3 Safe)
  std::uint8_t emergency_reason = 0;  ///< the DBC's Reason of the rig's emergency (0: none)
};

class Rig {
 public:
  virtual ~Rig() = default;
  [[nodiscard]] virtual std::size_t axes() const noexcept = 0;

  /// Start-up, off the RT thread (may block and allocate): find the rig and check it can run
  /// (the CAN rig waits for its status frame). kOk, or kError with why() saying what failed.
  virtual RigStatus configure() noexcept { return RigStatus::kOk; }
  /// RT thread, before the first period: from here on read() and write() run the rig.
  virtual RigStatus activate() noexcept { return RigStatus::kOk; }
  /// RT thread, after the last period (the loop has commanded coils off): stop driving it.
  virtual RigStatus deactivate() noexcept { return RigStatus::kOk; }
  /// What the last failed lifecycle call or the rig's own shut-down was about ("" if none).
  [[nodiscard]] virtual const char* why() const noexcept { return ""; }

  /// Real-time safe: the newest sample (kNoNewSample: the last one, held).
  virtual RigStatus read(RigSample& sample) noexcept = 0;
  /// Real-time safe: applies the command until the next write.
  virtual RigStatus write(const RigCommand& command) noexcept = 0;
  [[nodiscard]] virtual RigHealth health() const noexcept = 0;
  /// "sim", "can": for logs and status.
  [[nodiscard]] virtual const char* backend() const noexcept = 0;
  /// The rig's own clock [s], from 0 when it was opened: the sim rig's simulated plant time, a
  /// hardware rig's time since it started. Fault schedules (FaultSpec::t_s) run on it.
  [[nodiscard]] virtual double time_s() const noexcept = 0;

  /// Whether a loop without real-time scheduling may levitate on this rig (only with
  /// rt.allow_non_realtime): true for hardware, whose late periods are missed current updates
  /// on a rotor in the air; the sim rig's plant waits for the loop.
  [[nodiscard]] virtual bool requires_realtime() const noexcept { return true; }
  /// Whether the rig can clock the loop (Pacing::kRig): it has a sample stream to wait on.
  [[nodiscard]] virtual bool can_pace() const noexcept { return false; }
  /// Real-time safe, Pacing::kRig only: waits until a fresh sample has arrived or
  /// CLOCK_MONOTONIC reaches deadline_ns, whichever is first; true if one has.
  virtual bool wait_for_sample(std::int64_t deadline_ns) noexcept {
    (void)deadline_ns;
    return false;
  }
};

}  // namespace ambd::daemon
