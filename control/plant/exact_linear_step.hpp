#pragma once
// The exact solution over one control period of a plant's dynamics away from the touchdown
// ring, where they are linear: current references held (zero-order hold), gravity constant
// and the unbalance force turning with the rotor. It replaces the RK4 sub-steps there.
#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Core>

namespace ambd::plant {

/// Speed grid of ExactLinearStep's cached discretisations [Hz] (see the class comment).
inline constexpr double kDefaultSpeedGrid_hz = 1.0;

/// The linear time-invariant part of a plant, with the rotor speed omega held:
///   x' = (a0 + omega a1) x + b u + omega^2 g (cos theta, sin theta),  theta' = omega,
/// u the held inputs (current references, and a constant 1 whose column of b is gravity), g
/// the unbalance force per omega^2 on the state derivatives, theta the rotor angle.
///
/// With the augmented state X = [x; u; q], q = omega^2 (cos theta, sin theta), q' = omega J q
/// (J the quarter turn), X' = M(omega) X exactly, and one period dt is X(dt) = e^{M dt} X(0):
/// the exact zero-order-hold discretisation, including the unbalance force's turning within
/// the period. Only the top N rows [Phi, Gamma_u, Gamma_q] are kept.
///
/// M depends on the speed (gyroscopic terms, the turning of q), so the rows are computed
/// (balanced, then Eigen's scaling-and-squaring Pade matrix exponential) at grid speeds
/// j * grid_hz and interpolated linearly in speed between the two grid points around the
/// present speed. A speed exactly on the grid (200 Hz, standing still) uses one grid point
/// and is exact to rounding. Between grid points the interpolation error of a row, relative
/// to its largest entry, is at most f (1 - f) / 2 (2 pi grid_hz dt)^2 max(1, |a1|)^2 (f the
/// fraction of the cell; dt^2 a1^2 is the leading second derivative in omega): 8.5e-8 at
/// 1 Hz and 10 kHz for model C, whose |a1| = J_z / J_r = 1.31 (tested). In closed loop
/// through a 0-200 Hz ramp that keeps the displacements within 2e-13 m of RK4 with 64
/// sub-steps (plant_exact_step_test.cpp). The two most recent grid points are cached; a
/// step that reaches a new one computes it: one matrix exponential of size N + U + 2 (model
/// C: 19, about 1.7e5 instructions, tens of microseconds), no allocation.
template <int N, int U>
class ExactLinearStep {
 public:
  static constexpr int kAugmented = N + U + 2;
  using State = Eigen::Matrix<double, N, 1>;
  using Input = Eigen::Matrix<double, U, 1>;
  using Rows = Eigen::Matrix<double, N, kAugmented>;

  struct Model {
    Eigen::Matrix<double, N, N> a0 = Eigen::Matrix<double, N, N>::Zero();
    Eigen::Matrix<double, N, N> a1 = Eigen::Matrix<double, N, N>::Zero();
    Eigen::Matrix<double, N, U> b = Eigen::Matrix<double, N, U>::Zero();
    Eigen::Matrix<double, N, 2> g = Eigen::Matrix<double, N, 2>::Zero();
  };

  /// grid_hz must be positive and finite (the plants pass kDefaultSpeedGrid_hz).
  explicit ExactLinearStep(const Model& model, double grid_hz = kDefaultSpeedGrid_hz) noexcept
      : model_(model), grid_hz_(grid_hz) {}

  /// Real-time safe. Advances x by dt_s at speed_hz (held), with the held inputs u and the
  /// rotor angle's phasor (cos, sin) at the start of the period.
  void advance(double dt_s, double speed_hz, const Eigen::Vector2d& phasor0, const Input& u,
               State& x) noexcept {
    if (dt_s != dt_s_) {
      dt_s_ = dt_s;
      for (Slot& s : slots_) s.valid = false;
    }
    const double cell = std::floor(speed_hz / grid_hz_);
    const double frac = speed_hz / grid_hz_ - cell;
    const auto j = static_cast<long>(cell);
    const double omega = 2.0 * std::numbers::pi * speed_hz;
    Eigen::Matrix<double, kAugmented, 1> v;
    v.template head<N>() = x;
    v.template segment<U>(N) = u;
    v.template tail<2>() = (omega * omega) * phasor0;
    // lazyProduct: the small fixed-size product unrolled in place (the default product
    // goes through the general matrix-vector kernel, several times slower at this size).
    const Rows& lo = rows_at(j, j + 1);
    if (frac == 0.0) {
      x.noalias() = lo.lazyProduct(v);
      return;
    }
    const Rows& hi = rows_at(j + 1, j);
    const State x_lo = lo.lazyProduct(v);
    const State x_hi = hi.lazyProduct(v);
    x = x_lo + frac * (x_hi - x_lo);
  }

  /// Analysis and tests: the rows [Phi, Gamma_u, Gamma_q] at exactly speed_hz.
  [[nodiscard]] Rows rows(double dt_s, double speed_hz) const noexcept;

  [[nodiscard]] double grid_hz() const noexcept { return grid_hz_; }

 private:
  struct Slot {
    long index = 0;
    bool valid = false;
    Rows rows = Rows::Zero();
  };

  /// The cached rows of grid point `index`, computing them into the slot not holding `keep`.
  const Rows& rows_at(long index, long keep) noexcept {
    for (Slot& s : slots_) {
      if (s.valid && s.index == index) return s.rows;
    }
    Slot& target = (slots_[0].valid && slots_[0].index == keep) ? slots_[1] : slots_[0];
    target.rows = rows(dt_s_, static_cast<double>(index) * grid_hz_);
    target.index = index;
    target.valid = true;
    return target.rows;
  }

  Model model_;
  double grid_hz_;
  double dt_s_ = 0.0;
  std::array<Slot, 2> slots_{};
};

// Defined in exact_linear_step.cpp for the built-in plants' sizes (keeps Eigen's
// MatrixFunctions out of every includer).
extern template class ExactLinearStep<6, 3>;
extern template class ExactLinearStep<12, 5>;

}  // namespace ambd::plant
