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
    half_h_s_ = 0.5 * h_s;
    count_ = 2 * (sub_steps < kMaxSubSteps ? sub_steps : kMaxSubSteps) + 1;
    const double rot_c = std::cos(omega_rad_s * half_h_s_);
    const double rot_s = std::sin(omega_rad_s * half_h_s_);
    double c = std::cos(angle0_rad);
    double s = std::sin(angle0_rad);
    for (int k = 0; k < count_; ++k) {
      table_[k] = Eigen::Vector2d(c, s);
      const double next_c = c * rot_c - s * rot_s;
      s = s * rot_c + c * rot_s;
      c = next_c;
    }
  }

  /// Real-time safe. (cos, sin) of the angle at tau_s, which must be a stage time of the
  /// prepared step (it is rounded to the nearest one).
  [[nodiscard]] const Eigen::Vector2d& at(double tau_s) const noexcept {
    long k = std::lround(tau_s / half_h_s_);
    if (k < 0) k = 0;
    if (k >= count_) k = count_ - 1;
    return table_[static_cast<std::size_t>(k)];
  }

 private:
  std::array<Eigen::Vector2d, 2 * kMaxSubSteps + 1> table_{};
  double half_h_s_ = 1.0;
  int count_ = 1;
};

}  // namespace ambd::plant
