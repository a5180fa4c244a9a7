#pragma once
// The loop's excitation test (issue 14, docs/commissioning.md): a stepped sine added, one axis
// and one frequency at a time, while levitated.
// - Sensitivity (ISO 14839-3's arrangement): the test signal d is added at the controller's
//   input, at the summing point after the sensor, so the controller sees e = x + d; then
//   S = E/D, T = 1 - S = -X/D and L = -X/E.
// - Plant: the test signal is added to the control current before the limiter, so the rig is
//   commanded i = u + d; then G = X/I.
// The RT side only adds the signal and correlates three channels (excitation, sensed
// displacement, commanded current) per frequency (stepped_sine.hpp); each finished frequency
// goes out as one ExcitationRecord on a ring, and the estimates are made off the RT thread
// (control/design/measured_response.hpp). It stops at once -- the period the supervisor
// decides it, before the signal is added -- when the supervisor leaves levitated (a trip, a
// land, compensation) or the displacement reaches ISO 14839-2 zone C.
#include <array>
#include <cstdint>

#include "control/controllers/controller.hpp"
#include "control/dsp/stepped_sine.hpp"
#include "daemon/rt/param_mailbox.hpp"
#include "daemon/rt/spsc_ring.hpp"
#include "supervisor/supervisor.hpp"

namespace ambd::daemon {

enum class ExcitationKind : std::uint8_t {
  kSensitivity,  ///< at the controller's input [m]
  kPlant,        ///< at the control current [A]
};

/// The largest excitation amplitudes a plan may ask for.
struct ExcitationLimits {
  double max_displacement_m = 20e-6;
  double max_current_A = 0.5;
};

inline constexpr std::size_t kMaxExcitationFrequencies = 128;

/// A whole test: the axes in axis_mask one after the other, each over every frequency.
struct ExcitationPlan {
  std::uint32_t id = 0;
  ExcitationKind kind = ExcitationKind::kSensitivity;
  std::uint32_t axis_mask = 0;
  double amplitude = 0.0;  ///< [m] (sensitivity) or [A] (plant)
  std::array<double, kMaxExcitationFrequencies> frequencies_hz{};
  std::uint32_t frequency_count = 0;
  control::SteppedSineSettings settings{};
};

/// What the test says, in order: started or refused; one point per finished frequency;
/// finished or stopped.
struct ExcitationRecord {
  enum class Type : std::uint8_t { kStarted, kRefused, kPoint, kFinished, kStopped };
  enum class Why : std::uint8_t {
    kNone,
    kNotLevitated,    ///< refused: the supervisor is not in levitated
    kBusy,            ///< refused: a test is running
    kBadPlan,         ///< refused: no axis, no frequency, a frequency out of range
    kAmplitudeLimit,  ///< refused: above ExcitationLimits
    kLeftLevitated,   ///< stopped: the supervisor left levitated (trip, land, compensation)
    kZoneC,           ///< stopped: the displacement reached zone C
  };
  Type type = Type::kPoint;
  Why why = Why::kNone;
  std::uint32_t id = 0;
  double t_s = 0.0;
  supervisor::State state = supervisor::State::kIdle;  ///< kStopped: the state it saw
  std::uint32_t axis = 0;
  std::uint32_t index = 0;  ///< the frequency's place in the plan
  double amplitude = 0.0;
  control::SineCorrelation correlation{};  ///< kPoint
};

using ExcitationPlanBox = ParamMailbox<ExcitationPlan>;
using ExcitationRing = SpscRing<ExcitationRecord, 256>;

[[nodiscard]] const char* to_string(ExcitationRecord::Why why) noexcept;

class ExcitationTest {
 public:
  ExcitationTest(double period_s, std::size_t axes, ExcitationLimits limits) noexcept
      : period_s_(period_s), axes_(axes), limits_(limits) {}

  /// After the supervisor's decision: a new plan from the box (started or refused), and the
  /// stop conditions on a running test. Records go to out (dropped if it is full).
  void update(ExcitationPlanBox* plans, const supervisor::Decision& d, double now_s,
              ExcitationRing* out) noexcept;
  /// The signal into the controller's input (sensitivity tests).
  void add_to_controller_input(control::Measurement& fed) const noexcept;
  /// The signal onto the control current, before the limiter (plant tests).
  void add_to_current(control::AxisArray& current_A) const noexcept;
  /// The period's channels, after the limiter: the sensed displacement and commanded current.
  void record(const control::AxisArray& displacement_m, const control::AxisArray& current_A,
              double now_s, ExcitationRing* out) noexcept;

  [[nodiscard]] bool running() const noexcept { return running_; }
  /// The signal added this period on its axis (0 when none runs).
  [[nodiscard]] double value() const noexcept {
    return running_ ? plan_.amplitude * sine_.unit() : 0.0;
  }

 private:
  ExcitationRecord::Why check(const ExcitationPlan& p,
                              const supervisor::Decision& d) const noexcept;
  /// The next frequency (or axis); false when the plan is done.
  bool start_next() noexcept;
  void emit(ExcitationRecord::Type type, ExcitationRecord::Why why, double now_s,
            supervisor::State state, ExcitationRing* out) noexcept;

  double period_s_;
  std::size_t axes_;
  ExcitationLimits limits_;
  ExcitationPlan plan_{};
  control::SteppedSine sine_{};
  std::uint32_t axis_ = 0;
  std::uint32_t index_ = 0;
  bool running_ = false;
};

}  // namespace ambd::daemon
