// The decoupled axes' design model and LQR, and the observer's gains and convergence.
#include "control/design/decoupled_lqr_design.hpp"

#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "control/controllers/hybrid_bearing_inverse.hpp"
#include "control/controllers/hybrid_bearing_observer.hpp"
#include "control/dsp/state_space.hpp"
#include "control/plant/model_b.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;
constexpr double kTamp = 0.0223 / 10.7 / (1.0 + 2.5 * 10.0 / 10.7);  // eq (7): 0.625 ms

TEST(DecoupledLqrDesign, ContinuousFormIsPaperBsGain) {
  DecoupledLqrSpec s;
  s.form = LqrForm::kContinuous;
  const DecoupledLqr d = design_decoupled_lqr(s);
  ASSERT_EQ(d.lqr.k.rows(), 2);
  ASSERT_EQ(d.lqr.k.cols(), 4);
  EXPECT_NEAR(d.lqr.k(0, 0), std::sqrt(8e11), 1e-3);
  EXPECT_NEAR(d.lqr.k(0, 1), std::sqrt(3e7 + 2 * std::sqrt(8e11)), 1e-6);
  EXPECT_NEAR(d.lqr.k(1, 2), std::sqrt(8e11), 1e-3);
  EXPECT_NEAR(d.lqr.k(0, 2), 0.0, 1e-6);
}

// The sampled model against a fine simulation of what it stands for: x'' = alpha, alpha' =
// (w - alpha) / T_AMP, with w held over each period at (phi_{k-d} - a alpha(t_k)) / (1 - a)
// computed from the simulated alpha, so that alpha reaches phi_{k-d} at the period's end.
TEST(DecoupledLqrDesign, SampledAxisModelMatchesAFineSimulation) {
  for (int delay : {0, 1, 2}) {
    Eigen::MatrixXd a;
    Eigen::MatrixXd b;
    decoupled_axis_model(kTs, kTamp, delay, a, b);
    const double pole = std::exp(-kTs / kTamp);
    std::vector<double> phi(60);
    for (std::size_t k = 0; k < phi.size(); ++k) {
      phi[k] = 30.0 * std::sin(0.37 * static_cast<double>(k)) + (k > 20 ? 15.0 : 0.0);
    }
    auto phi_at = [&](long k) { return k < 0 ? 0.0 : phi[static_cast<std::size_t>(k)]; };
    Eigen::VectorXd z = Eigen::VectorXd::Zero(a.rows());
    double x = 0.0, v = 0.0, alpha = 0.0;
    constexpr int kFine = 2000;
    const double h = kTs / kFine;
    for (long k = 0; k < static_cast<long>(phi.size()); ++k) {
      const double w = (phi_at(k - delay) - pole * alpha) / (1.0 - pole);
      for (int i = 0; i < kFine; ++i) {  // RK4 on the linear chain
        auto f = [&](double xv, double vv, double av, double& dx, double& dv, double& da) {
          (void)xv;
          dx = vv;
          dv = av;
          da = (w - av) / kTamp;
        };
        double k1x, k1v, k1a, k2x, k2v, k2a, k3x, k3v, k3a, k4x, k4v, k4a;
        f(x, v, alpha, k1x, k1v, k1a);
        f(x + h / 2 * k1x, v + h / 2 * k1v, alpha + h / 2 * k1a, k2x, k2v, k2a);
        f(x + h / 2 * k2x, v + h / 2 * k2v, alpha + h / 2 * k2a, k3x, k3v, k3a);
        f(x + h * k3x, v + h * k3v, alpha + h * k3a, k4x, k4v, k4a);
        x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
        alpha += h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
      }
      z = a * z + b * phi_at(k);
      EXPECT_NEAR(z(0), x, 1e-9 * std::abs(x) + 1e-16) << "delay " << delay << " k " << k;
      EXPECT_NEAR(z(1), v, 1e-9 * std::abs(v) + 1e-13) << "delay " << delay << " k " << k;
      EXPECT_NEAR(alpha, phi_at(k - delay), 1e-9 * std::abs(phi_at(k - delay)) + 1e-9);
    }
  }
}

// The sampled design keeps the paper's slow pole (163 rad/s: the delay and the amplifier
// matter only near the fast one) and is stable.
TEST(DecoupledLqrDesign, DiscreteFormKeepsTheSlowPoleAndIsStable) {
  for (int delay : {0, 1, 3}) {
    DecoupledLqrSpec s;
    s.ts_s = kTs;
    s.amplifier_time_constant_s = kTamp;
    s.delay_samples = delay;
    const DecoupledLqr d = design_decoupled_lqr(s);
    EXPECT_EQ(d.states_per_axis, 3 + delay);
    EXPECT_EQ(d.lqr.k.cols(), 2 * (3 + delay));
    double slowest = 1e9;
    for (Eigen::Index i = 0; i < d.lqr.closed_loop_poles.size(); ++i) {
      const std::complex<double> z = d.lqr.closed_loop_poles(i);
      EXPECT_LT(std::abs(z), 1.0);
      if (std::abs(z) > 1e-6) slowest = std::fmin(slowest, -std::log(std::abs(z)) / kTs);
    }
    EXPECT_NEAR(slowest, 163.4, 0.05 * 163.4) << delay;
  }
}

TEST(DecoupledLqrDesign, BadSpecsAreRejected) {
  DecoupledLqrSpec s;
  s.amplifier_time_constant_s = kTamp;
  s.r[0] = 0.0;
  EXPECT_THROW((void)design_decoupled_lqr(s), std::invalid_argument);
  s.r[0] = 1.0;
  s.delay_samples = kMaxDelaySamples + 1;
  EXPECT_THROW((void)design_decoupled_lqr(s), std::invalid_argument);
  s.delay_samples = 1;
  s.amplifier_time_constant_s = 0.0;
  EXPECT_THROW((void)design_decoupled_lqr(s), std::invalid_argument);
}

// Ackermann's gains put the eigenvalues of Phi (I - l C) where asked.
TEST(BearingObserver, GainsPlaceTheErrorEigenvalues) {
  const double lambda2 = 2.565e6 / 20.0;
  for (const auto& [pole, dpole] :
       {std::pair{0.3, 0.97}, std::pair{0.5, -1.0}, std::pair{0.1, 0.5}}) {
    const std::array<double, 3> l = observer_gains(kTs, lambda2, pole, dpole);
    StateSpace c;
    c.A = Eigen::MatrixXd::Zero(3, 3);
    c.A(0, 1) = 1.0;
    c.A(1, 0) = lambda2;
    c.A(1, 2) = 1.0;
    c.B = Eigen::MatrixXd::Zero(3, 1);
    c.C = Eigen::MatrixXd::Zero(1, 3);
    c.D = Eigen::MatrixXd::Zero(1, 1);
    Eigen::MatrixXd phi = zoh(c, kTs).A;
    const int n = dpole < 0.0 ? 2 : 3;
    phi.conservativeResize(n, n);
    Eigen::MatrixXd lc = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) lc(i, 0) = l[static_cast<std::size_t>(i)];
    const Eigen::VectorXcd ev = (phi * (Eigen::MatrixXd::Identity(n, n) - lc)).eigenvalues();
    // Sum and product of the eigenvalues (a double pole is ill-conditioned one by one).
    const std::complex<double> sum = ev.sum();
    const std::complex<double> prod = ev.prod();
    const double want_sum = 2 * pole + (n == 3 ? dpole : 0.0);
    const double want_prod = pole * pole * (n == 3 ? dpole : 1.0);
    // Ackermann's observability matrix spans Ts^2: a few digits go.
    EXPECT_NEAR(sum.real(), want_sum, 1e-7);
    EXPECT_NEAR(prod.real(), want_prod, 1e-7);
    EXPECT_NEAR(sum.imag(), 0.0, 1e-9);
    if (n == 2) {
      EXPECT_EQ(l[2], 0.0);
    }
  }
}

// On model B itself (no noise), free of any controller: the rotor held at rest in the plant's
// equilibrium while the plant's gravity is 5 % above the nominal model's. The observer, started
// without velocity and disturbance, finds v = 0 and the missing acceleration
// -(g_plant - g_nominal), as its disturbance.
TEST(BearingObserver, FindsTheAccelerationTheNominalModelMisses) {
  plant::ModelBParams mp;
  mp.noise = {0.0, 0.0};
  mp.bearing.gravity_m_s2 = 9.81 * 1.05;
  plant::ModelBPlant plant(mp, 1);
  ASSERT_TRUE(plant.place_rotor_in_equilibrium(0.0, 0.0));
  const AxisArray hold{plant.state()(2), plant.state()(5), 0.0, 0.0};
  const HybridBearingInverse nominal(plant::HybridBearingParams{}, 0.5);
  BearingObserverParams op;
  op.ts_s = kTs;
  op.amplifier_time_constant_s = kTamp;
  op.disturbance_bandwidth_rad_s = 300.0;
  BearingObserver obs(nominal, op);
  for (int k = 0; k < 300; ++k) {  // 30 ms = 9 time constants of the disturbance pole
    const Measurement m = plant.sample();
    const std::array<double, 2> pos{m.displacement_m[0], m.displacement_m[1]};
    const std::array<double, 2> cur{m.current_A[0], m.current_A[1]};
    if (k == 0) {
      obs.initialise(pos, cur);
    } else {
      obs.correct(pos, cur);
    }
    obs.advance({hold[0], hold[1]});
    plant.step(kTs, hold);
  }
  const BearingEstimate& e = obs.estimate();
  EXPECT_NEAR(e.disturbance_m_s2[1], -0.05 * 9.81, 0.01 * 0.05 * 9.81);
  EXPECT_NEAR(e.disturbance_m_s2[0], 0.0, 1e-6);
  EXPECT_NEAR(e.velocity_m_s[1], 0.0, 1e-6);
  EXPECT_NEAR(e.position_m[1], plant.state()(3), 1e-9);
}

// A moving rotor: it starts at 20 um with 5 mm/s, the observer at rest where the sensor reads.
// After a few observer time constants the velocity estimate is the plant's to 0.1 %.
TEST(BearingObserver, EstimatesTheVelocity) {
  plant::ModelBParams mp;
  mp.noise = {0.0, 0.0};
  plant::ModelBPlant plant(mp, 1);
  ASSERT_TRUE(plant.place_rotor_in_equilibrium(20e-6, 0.0));
  plant::ModelBPlant::State s = plant.state();
  s(1) = 5e-3;
  s(4) = -2e-3;
  plant.place_state(s);
  const AxisArray hold{s(2), s(5), 0.0, 0.0};
  const HybridBearingInverse nominal(plant::HybridBearingParams{}, 0.5);
  BearingObserverParams op;
  op.ts_s = kTs;
  op.amplifier_time_constant_s = kTamp;
  op.bandwidth_rad_s = 12000.0;
  BearingObserver obs(nominal, op);
  for (int k = 0; k < 20; ++k) {  // 2 ms: 24 time constants of the 12000 rad/s observer
    const Measurement m = plant.sample();
    const std::array<double, 2> pos{m.displacement_m[0], m.displacement_m[1]};
    const std::array<double, 2> cur{m.current_A[0], m.current_A[1]};
    if (k == 0) {
      obs.initialise(pos, cur);
    } else {
      obs.correct(pos, cur);
    }
    if (k == 19) break;
    obs.advance({hold[0], hold[1]});
    plant.step(kTs, hold);
  }
  EXPECT_NEAR(obs.estimate().velocity_m_s[0], plant.state()(1), 1e-3 * std::abs(plant.state()(1)));
  EXPECT_NEAR(obs.estimate().velocity_m_s[1], plant.state()(4), 1e-3 * std::abs(plant.state()(4)));
}

}  // namespace
}  // namespace ambd::control
