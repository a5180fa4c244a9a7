#pragma once
// cos and sin of the rotor angle at every RK4 stage time of one step, from two sin/cos
// evaluations per step instead of one per stage (the trigonometry would otherwise be the
// largest cost of a plant step).
#include <array>
#include <cmath>

#include <Eigen/Core>

namespace ambd::plant {

/// The most sub-steps per control period a plant takes; Rk4's sub-step count is clamped to it.
inline constexpr int kMaxSubSteps = 64;

/// The phasors (cos angle, sin angle) at tau = k h / 2, k = 0..2 n, for a step of n sub-steps
/// of length h starting at angle0 and turning at omega: RK4 evaluates only at those times.
class StagePhasors {
 public:
  /// Real-time safe. Prepares the table for one step (sub_steps <= kMaxSubSteps).
  void prepare(double angle0_rad, double omega_rad_s, double h_s, int sub_steps) noexcept {
    prepare(Eigen::Vector2d(std::cos(angle0_rad), std::sin(angle0_rad)), omega_rad_s, h_s,
            sub_steps);
  }

  /// Real-time safe. The same from the start angle's phasor (cos, sin); the half-sub-step
  /// turn is recomputed only when the speed or the sub-step changes.
  void prepare(const Eigen::Vector2d& phasor0, double omega_rad_s, double h_s,
               int sub_steps) noexcept {
    inv_half_h_ = 2.0 / h_s;
    count_ = 2 * (sub_steps < kMaxSubSteps ? sub_steps : kMaxSubSteps) + 1;
    const double half_turn_rad = omega_rad_s * 0.5 * h_s;
    if (half_turn_rad != half_turn_rad_) {
      half_turn_rad_ = half_turn_rad;
      rot_c_ = std::cos(half_turn_rad);
      rot_s_ = std::sin(half_turn_rad);
    }
    double c = phasor0.x();
    double s = phasor0.y();
    for (int k = 0; k < count_; ++k) {
      table_[static_cast<std::size_t>(k)] = Eigen::Vector2d(c, s);
      const double next_c = c * rot_c_ - s * rot_s_;
      s = s * rot_c_ + c * rot_s_;
      c = next_c;
    }
  }

  /// Real-time safe. (cos, sin) of the angle at tau_s, which must be a stage time of the
  /// prepared step (it is rounded to the nearest one).
  [[nodiscard]] const Eigen::Vector2d& at(double tau_s) const noexcept {
    // Round to nearest by truncation of a non-negative value (std::lround is a library call).
    const double scaled = tau_s * inv_half_h_ + 0.5;
    int k = scaled > 0.0 ? static_cast<int>(scaled) : 0;
    if (k >= count_) k = count_ - 1;
    return table_[static_cast<std::size_t>(k)];
  }

 private:
  std::array<Eigen::Vector2d, 2 * kMaxSubSteps + 1> table_{};
  double inv_half_h_ = 1.0;
  int count_ = 1;
  double half_turn_rad_ = 0.0;  ///< the last prepare()'s half-sub-step turn, and its phasor
  double rot_c_ = 1.0;
  double rot_s_ = 0.0;
};

}  // namespace ambd::plant
