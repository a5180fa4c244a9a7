#pragma once
// The rotor's angle as the drive turns it: the plant does not model the drive, it is told
// the speed and integrates the angle, and it raises the once-per-revolution mark.
#include <cmath>
#include <numbers>

#include <Eigen/Core>

namespace ambd::plant {

/// Angle in [0, 2 pi), integrated from the imposed speed. The once-per-rev mark sits at
/// angle 0: passing it (either direction) latches a flag that take_once_per_rev() reads and
/// clears, so a sampler sees the mark exactly once even if it samples less often than the
/// plant advances. It also keeps the angle's phasor (cos, sin) by rotating it each step,
/// re-anchored on the angle every kPhasorResyncSteps steps, so the plant's unbalance and
/// runout need no trigonometry per period.
class RotorKinematics {
 public:
  /// Real-time safe. Sets the speed for what follows; a non-finite speed is taken as 0.
  void set_speed_hz(double speed_hz) noexcept {
    speed_hz_ = std::isfinite(speed_hz) ? speed_hz : 0.0;
    omega_rad_s_ = 2.0 * std::numbers::pi * speed_hz_;
  }

  [[nodiscard]] double speed_hz() const noexcept { return speed_hz_; }
  [[nodiscard]] double omega_rad_s() const noexcept { return omega_rad_s_; }
  /// In [0, 2 pi).
  [[nodiscard]] double angle_rad() const noexcept { return angle_rad_; }
  /// (cos, sin) of angle_rad(), to within a few 1e-14 (the rounding of at most
  /// kPhasorResyncSteps rotations).
  [[nodiscard]] const Eigen::Vector2d& phasor() const noexcept { return phasor_; }

  /// Real-time safe. The angle tau_s later at the present speed, not wrapped: for evaluating
  /// the ODE at integrator stages inside a step (speed is held over a step).
  [[nodiscard]] double angle_after(double tau_s) const noexcept {
    return angle_rad_ + omega_rad_s_ * tau_s;
  }

  /// Real-time safe. Advances the angle by dt_s at the present speed.
  void advance(double dt_s) noexcept {
    constexpr double kTwoPi = 2.0 * std::numbers::pi;
    const double unwrapped = angle_rad_ + omega_rad_s_ * dt_s;
    if (unwrapped >= kTwoPi || unwrapped < 0.0) once_per_rev_ = true;
    double a = std::fmod(unwrapped, kTwoPi);
    if (a < 0.0) a += kTwoPi;
    if (!(a < kTwoPi)) a = 0.0;  // fmod + 2 pi can round up to exactly 2 pi
    angle_rad_ = a;
    if (++steps_since_resync_ >= kPhasorResyncSteps) {
      steps_since_resync_ = 0;
      phasor_ = Eigen::Vector2d(std::cos(a), std::sin(a));
      return;
    }
    const double turn_rad = omega_rad_s_ * dt_s;
    if (turn_rad != turn_rad_) {  // the speed or the period changed
      turn_rad_ = turn_rad;
      turn_ = Eigen::Vector2d(std::cos(turn_rad), std::sin(turn_rad));
    }
    phasor_ = Eigen::Vector2d(phasor_.x() * turn_.x() - phasor_.y() * turn_.y(),
                              phasor_.y() * turn_.x() + phasor_.x() * turn_.y());
  }

  /// Real-time safe. True once after the mark passed since the last call.
  [[nodiscard]] bool take_once_per_rev() noexcept {
    const bool passed = once_per_rev_;
    once_per_rev_ = false;
    return passed;
  }

 private:
  double speed_hz_ = 0.0;
  double omega_rad_s_ = 0.0;
  static constexpr int kPhasorResyncSteps = 64;

  double angle_rad_ = 0.0;
  Eigen::Vector2d phasor_{1.0, 0.0};
  double turn_rad_ = 0.0;  ///< the last step's turn, and its phasor
  Eigen::Vector2d turn_{1.0, 0.0};
  int steps_since_resync_ = 0;
  bool once_per_rev_ = false;
};

}  // namespace ambd::plant
