#pragma once
// The supervisor's fade of a harmonic controller's output after compensation is dropped
// (CompensationControl::fade_compensation): the harmonic part of the last compensating command
// is held and added, scaled by the supervisor's weight, beside a PID that continues from its
// own part, so that the command does not step by the whole harmonic output at the hand-over.
// One implementation for every harmonic controller (compound, generalized notch).
//
// Real-time safe: no allocation, noexcept.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "control/controllers/pid_controller.hpp"
#include "control/dsp/axes.hpp"

namespace ambd::control {

class HarmonicFade {
 public:
  /// At the hand-over (compensation dropped while it ran): the harmonic part of the last
  /// command. The controller has made its PID continue from the whole last command.
  void hold(const AxisArray& harmonic_A) noexcept {
    held_A_ = harmonic_A;
    pending_ = true;
  }

  /// The supervisor's weight for this period (clamped to [0, 1]; non-finite -> 0). At the first
  /// call after hold() the PID is rebased to continue from its own part (last command minus the
  /// held part), and the held part fades beside it from then on until a call with 0.
  void set_weight(double weight, PidController& pid, const AxisArray& last_command_A,
                  std::size_t axes) noexcept {
    const double w = std::isfinite(weight) ? std::clamp(weight, 0.0, 1.0) : 0.0;
    if (pending_) {
      pending_ = false;
      AxisArray target{};
      for (std::size_t a = 0; a < axes; ++a) {
        target[a] = last_command_A[a] - held_A_[a] - pid.axis(a).derivative_A();
      }
      pid.track(target);
      fading_ = true;
    }
    weight_ = fading_ ? w : 0.0;
    if (w <= 0.0) fading_ = false;
  }

  /// Adds the faded held part to the command u (nothing unless fading).
  void add_to(AxisArray& u, std::size_t axes) const noexcept {
    if (!fading_) return;
    for (std::size_t a = 0; a < axes; ++a) u[a] += weight_ * held_A_[a];
  }

  /// Compensation back on, or a controller reset: nothing held.
  void clear() noexcept {
    pending_ = false;
    fading_ = false;
    weight_ = 0.0;
  }

 private:
  AxisArray held_A_{};
  bool pending_ = false;
  bool fading_ = false;
  double weight_ = 0.0;
};

}  // namespace ambd::control
