#include "control/controllers/hybrid_bearing_observer.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

#include "control/dsp/state_space.hpp"

namespace ambd::control {
namespace {

// Ackermann's observer formula: lp = phi(A) O^-1 e_n puts eig(A - lp C) at the poles; the
// current-estimator gain is l = A^-1 lp (the error of the prediction is A (I - l C) e).
template <int N>
Eigen::Matrix<double, N, 1> ackermann_current_estimator(const Eigen::Matrix<double, N, N>& a,
                                                        const std::array<double, N>& poles) {
  using M = Eigen::Matrix<double, N, N>;
  M phi = M::Identity();
  for (double p : poles) phi = phi * (a - p * M::Identity());
  M obs;
  Eigen::Matrix<double, 1, N> row = Eigen::Matrix<double, 1, N>::Zero();
  row(0) = 1.0;
  for (int i = 0; i < N; ++i) {
    obs.row(i) = row;
    row = row * a;
  }
  Eigen::Matrix<double, N, 1> en = Eigen::Matrix<double, N, 1>::Zero();
  en(N - 1) = 1.0;
  const Eigen::Matrix<double, N, 1> lp = phi * obs.fullPivLu().solve(en);
  return a.fullPivLu().solve(lp);
}

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

std::array<double, 3> observer_gains(double ts_s, double lambda2_per_s2, double pole,
                                     double disturbance_pole) {
  StateSpace c;
  c.A = Eigen::MatrixXd::Zero(3, 3);
  c.A(0, 1) = 1.0;
  c.A(1, 0) = lambda2_per_s2;
  c.A(1, 2) = 1.0;
  c.B = Eigen::MatrixXd::Zero(3, 1);
  c.C = Eigen::MatrixXd::Zero(1, 3);
  c.D = Eigen::MatrixXd::Zero(1, 1);
  const Eigen::MatrixXd phi = zoh(c, ts_s).A;
  if (disturbance_pole < 0.0) {
    const Eigen::Matrix2d a2 = phi.topLeftCorner(2, 2);
    const Eigen::Vector2d l = ackermann_current_estimator<2>(a2, {pole, pole});
    return {l(0), l(1), 0.0};
  }
  const Eigen::Matrix3d a3 = phi;
  const Eigen::Vector3d l = ackermann_current_estimator<3>(a3, {pole, pole, disturbance_pole});
  return {l(0), l(1), l(2)};
}

BearingObserver::BearingObserver(const HybridBearingInverse& model,
                                 const BearingObserverParams& params)
    : model_(&model), params_(params) {
  const BearingObserverParams& p = params;
  require(p.ts_s > 0.0 && std::isfinite(p.ts_s), "observer: ts_s must be positive");
  require(p.amplifier_time_constant_s > 0.0 && std::isfinite(p.amplifier_time_constant_s),
          "observer: the amplifier time constant must be positive");
  require(p.bandwidth_rad_s > 0.0 && std::isfinite(p.bandwidth_rad_s),
          "observer: bandwidth_rad_s must be positive");
  require(p.disturbance_bandwidth_rad_s >= 0.0 && std::isfinite(p.disturbance_bandwidth_rad_s),
          "observer: disturbance_bandwidth_rad_s must be >= 0");
  require(p.current_correction >= 0.0 && p.current_correction <= 1.0,
          "observer: current_correction must be in [0, 1]");
  const double tau = p.amplifier_time_constant_s;
  amp_pole_ = std::exp(-p.ts_s / tau);
  rate_weight_ = tau * (1.0 - amp_pole_);
  position_weight_ = tau * (p.ts_s - rate_weight_);

  // The error dynamics linearised at the centre, with the bias currents that hold the rotor.
  const plant::HybridBearing& bearing = model.bearing();
  double ix = 0.0;
  double iy = 0.0;
  if (!bearing.equilibrium_currents(0.0, 0.0, ix, iy)) {
    throw std::invalid_argument(
        "observer: the nominal bearing cannot hold the rotor at the centre");
  }
  const Eigen::Matrix<double, 2, 4> j = bearing.force_jacobian(0.0, 0.0, ix, iy);
  const double pole = std::exp(-p.bandwidth_rad_s * p.ts_s);
  const double d_pole = p.disturbance_bandwidth_rad_s > 0.0
                            ? std::exp(-p.disturbance_bandwidth_rad_s * p.ts_s)
                            : -1.0;
  for (int a = 0; a < 2; ++a) {
    stiffness_per_s2_[a] = j(a, a) / model.mass_kg();
    gains_[a] = observer_gains(p.ts_s, stiffness_per_s2_[a], pole, d_pole);
  }
}

void BearingObserver::initialise(const std::array<double, 2>& position_m,
                                 const std::array<double, 2>& current_A) noexcept {
  estimate_ = BearingEstimate{};
  estimate_.position_m = position_m;
  estimate_.current_A = current_A;
}

void BearingObserver::correct(const std::array<double, 2>& position_m,
                              const std::array<double, 2>& current_A) noexcept {
  for (int a = 0; a < 2; ++a) {
    const double e = position_m[a] - estimate_.position_m[a];
    estimate_.position_m[a] += gains_[a][0] * e;
    estimate_.velocity_m_s[a] += gains_[a][1] * e;
    estimate_.disturbance_m_s2[a] += gains_[a][2] * e;
    estimate_.current_A[a] += params_.current_correction * (current_A[a] - estimate_.current_A[a]);
  }
}

BearingEstimate BearingObserver::predict(
    const BearingEstimate& e, const std::array<double, 2>& current_ref_A) const noexcept {
  const BearingForceMap map = model_->force_map(e.position_m[0], e.position_m[1]);
  std::array<double, 2> a0{};
  std::array<double, 2> au{};
  model_->acceleration(map, e.current_A[0], e.current_A[1], a0[0], a0[1]);
  model_->acceleration(map, current_ref_A[0], current_ref_A[1], au[0], au[1]);
  const double ts = params_.ts_s;
  BearingEstimate n = e;
  for (int a = 0; a < 2; ++a) {
    const double held = au[a] + e.disturbance_m_s2[a];
    const double decaying = a0[a] - au[a];
    // The force is evaluated where the period starts; the rotor's motion over it changes the
    // displacement force by lambda^2 v t (first order, lambda^2 at the centre).
    const double drift = stiffness_per_s2_[a] * e.velocity_m_s[a];
    n.position_m[a] = e.position_m[a] + e.velocity_m_s[a] * ts + held * (0.5 * ts * ts) +
                      decaying * position_weight_ + drift * (ts * ts * ts / 6.0);
    n.velocity_m_s[a] =
        e.velocity_m_s[a] + held * ts + decaying * rate_weight_ + drift * (0.5 * ts * ts);
    n.current_A[a] = amp_pole_ * e.current_A[a] + (1.0 - amp_pole_) * current_ref_A[a];
  }
  return n;
}

}  // namespace ambd::control
