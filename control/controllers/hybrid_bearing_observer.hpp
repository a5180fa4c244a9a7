#pragma once
// The state estimator of the decoupled controller: what eq (13) needs and no sensor gives.
// Per axis it estimates the rotor velocity, a lumped disturbance acceleration (whatever the
// nominal model gets wrong: force-coefficient errors, passive stiffness, a misjudged weight)
// and the coil current, from the sensed displacement and the sensed current.
#include <array>

#include "control/controllers/hybrid_bearing_inverse.hpp"

namespace ambd::control {

/// Estimated state of both axes (index 0 = x, 1 = y).
struct BearingEstimate {
  std::array<double, 2> position_m{};
  std::array<double, 2> velocity_m_s{};
  std::array<double, 2> disturbance_m_s2{};  ///< acceleration the nominal model misses
  std::array<double, 2> current_A{};
};

struct BearingObserverParams {
  double ts_s = 1e-4;
  double amplifier_time_constant_s = 0.0;  ///< T_AMP of eq (7), nominal
  /// Two poles of the position/velocity error at e^{-omega Ts} (a discrete-time double pole).
  double bandwidth_rad_s = 5000.0;
  /// Pole of the disturbance estimate; 0 switches the disturbance state off (it stays 0).
  double disturbance_bandwidth_rad_s = 0.0;
  /// Weight of the sensed current against the amplifier model's prediction, in [0, 1]:
  /// i_hat = i_pred + c (i_sensed - i_pred). 1 trusts the sensor alone, 0 the model alone.
  double current_correction = 0.02;
};

/// An extended-state (Luenberger) observer on the nominal nonlinear model, current-estimator
/// form, real-time safe after construction:
///
///   correct (sample k):  e = x_sensed - x_hat;  x_hat += l1 e;  v_hat += l2 e;  d_hat += l3 e
///                        i_hat += c (i_sensed - i_hat)
///   predict (to k+1):    the rotor's acceleration from the nominal force (eqs 3-6, gravity) at
///                        x_hat with the current moving exponentially, as the amplifier (7)
///                        moves it, from i_hat towards the reference u held over the period:
///                        a(t) = a_u + (a_0 - a_u) e^{-t/T} + d_hat + lambda^2 v_hat t,
///                        integrated exactly (the last term: the displacement force changing
///                        as the rotor moves over the period);
///                        i_hat <- e^{-Ts/T} i_hat + (1 - e^{-Ts/T}) u.
///
/// The gains l place the eigenvalues of the error dynamics, linearised at the centre
/// (x'' = lambda^2 x + d, lambda^2 = (k_x + k_pr) / m), at e^{-omega Ts} (double, the
/// bandwidth) and e^{-omega_d Ts} (the disturbance), by Ackermann's formula on the sampled
/// model. The velocity is thus an observer estimate, not a filtered difference: the model
/// supplies the acceleration (the current is measured), the position error only corrects it.
class BearingObserver {
 public:
  /// Throws std::invalid_argument for a non-positive period, time constant or bandwidth, a
  /// negative disturbance bandwidth or a current weight outside [0, 1].
  BearingObserver(const HybridBearingInverse& model, const BearingObserverParams& params);

  /// Real-time safe: starts from a sample (position and current as sensed, at rest, no
  /// disturbance).
  void initialise(const std::array<double, 2>& position_m,
                  const std::array<double, 2>& current_A) noexcept;
  /// Real-time safe: the correction with sample k (the estimate becomes x_hat_{k|k}).
  void correct(const std::array<double, 2>& position_m,
               const std::array<double, 2>& current_A) noexcept;
  /// Real-time safe: one period ahead of e, with current reference u held over it.
  [[nodiscard]] BearingEstimate predict(const BearingEstimate& e,
                                        const std::array<double, 2>& current_ref_A) const noexcept;
  /// Real-time safe: the estimate becomes the prediction x_hat_{k+1|k}.
  void advance(const std::array<double, 2>& current_ref_A) noexcept {
    estimate_ = predict(estimate_, current_ref_A);
  }
  /// Real-time safe: replaces the estimate (used to roll back after a non-finite result).
  void set_estimate(const BearingEstimate& e) noexcept { estimate_ = e; }

  [[nodiscard]] const BearingEstimate& estimate() const noexcept { return estimate_; }
  /// l1 [1], l2 [1/s], l3 [1/s^2] of axis a (0 = x, 1 = y).
  [[nodiscard]] const std::array<double, 3>& gains(int axis) const noexcept { return gains_[axis]; }
  [[nodiscard]] const BearingObserverParams& params() const noexcept { return params_; }

 private:
  const HybridBearingInverse* model_;
  BearingObserverParams params_;
  std::array<std::array<double, 3>, 2> gains_{};
  std::array<double, 2> stiffness_per_s2_{};  // lambda^2 = (k_x + k_pr) / m at the centre
  double amp_pole_;                           // e^{-Ts/T}
  double rate_weight_;                        // int_0^Ts e^{-t/T} dt
  double position_weight_;                    // int_0^Ts int_0^t e^{-s/T} ds dt
  BearingEstimate estimate_;
};

/// Analysis time, exposed for tests: the current-estimator gains (l1, l2, l3) that put the
/// eigenvalues of e_{k+1} = Phi (I - l C) e_k at the given z, for the sampled model of
/// x'' = lambda2 x + d (states x, x', d; C = [1 0 0]). With disturbance_pole < 0 the
/// disturbance state is left out (l3 = 0, two poles).
[[nodiscard]] std::array<double, 3> observer_gains(double ts_s, double lambda2_per_s2, double pole,
                                                   double disturbance_pole);

}  // namespace ambd::control
