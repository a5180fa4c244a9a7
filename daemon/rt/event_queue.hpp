#pragma once
// The channels between the real-time loop and the rest of the daemon, one per direction:
// - CommandQueue: operator commands, non-RT -> RT (the loop takes at most one per period);
// - EventQueue: what happened in the loop (supervisor events, command replies, loop notices),
//   RT -> non-RT, fixed-size records; when full the loop drops and counts, it never waits.
#include <cstdint>

#include "daemon/rt/spsc_ring.hpp"
#include "supervisor/event.hpp"
#include "supervisor/operator_command.hpp"

namespace ambd::daemon {

/// Something the loop noticed itself (beyond the supervisor's events).
enum class LoopNotice : std::uint8_t {
  kNone,
  kNonFiniteCommand,  ///< the controller produced a non-finite current; the limiter zeroed it
  kRigReadFailed,     ///< the rig returned an error on read
  kRigWriteFailed,    ///< the rig returned an error on write
  kOverrun,           ///< a period's work ended after the next period's deadline
  kClockFailed,       ///< clock_nanosleep failed (not EINTR): the period ran without its wait
  /// The measured speed (value [Hz]) left a theta override's band: the schedule has theta again.
  kThetaOverrideEnded,
  /// A live parameter set's gains were refused by the controller (value: its revision): the
  /// validation off the RT thread should have caught it; the old gains stay.
  kParamsRefused,
  /// The rig reports an amplifier fault (value: the faulted axes, bit a for axis a).
  kRigAmpFault,
  /// The rig went to its safe state by itself (value: the DBC's Reason code, Rig::why()
  /// names it); the loop latches the deactivation.
  kRigEmergency,
};
inline constexpr std::size_t kLoopNoticeKinds = 10;
static_assert(static_cast<std::size_t>(LoopNotice::kRigEmergency) + 1 == kLoopNoticeKinds);

/// One record of the event queue. Trivially copyable, fixed size.
struct LoopEvent {
  enum class Kind : std::uint8_t {
    kSupervisor,
    kReply,
    kNotice,
    /// A runout calibration finished: the table is in the loop's RunoutBox (rt_loop.hpp);
    /// value is how far it still moved in its last revolution (a fraction, settled).
    kRunoutCalibrated,
    /// A runout calibration ended unsettled (value: that fraction, above the tolerance): the
    /// table in use stays.
    kRunoutCalibrationUnsettled,
    /// A running calibration was dropped because the supervisor left levitated; value is the
    /// state it went to (supervisor::State).
    kRunoutCalibrationAborted,
  };
  Kind kind = Kind::kSupervisor;
  supervisor::Event event{};         ///< kSupervisor
  supervisor::CommandReply reply{};  ///< kReply
  LoopNotice notice = LoopNotice::kNone;
  double t_s = 0.0;  ///< loop clock of the period it happened in
  /// kNotice: the largest figure that explains it (overrun [s], rig status, errno) over the
  /// periods it stands for; kRunout*: the calibration's figure.
  double value = 0.0;
  /// kNotice: the periods it stands for. Notices are coalesced on the RT side, at most one
  /// per kind per second, so a rig failing every period cannot fill the queue.
  std::uint32_t count = 1;
  double speed_hz = 0.0;  ///< kRunout*: the measured speed
};

inline constexpr std::size_t kEventQueueCapacity = 1024;
/// Notices never take the last this-many slots of the event queue: they are kept for the
/// supervisor's transitions, trips and the command replies, which are never coalesced.
inline constexpr std::size_t kEventSlotsKeptFromNotices = 256;
inline constexpr std::size_t kCommandQueueCapacity = 64;

using EventQueue = SpscRing<LoopEvent, kEventQueueCapacity>;
using CommandQueue = SpscRing<supervisor::OperatorCommand, kCommandQueueCapacity>;

}  // namespace ambd::daemon
