// Cross-check of the analysis blocks against the independent Python reading of paper A
// (shared/reference/model-check/amb000_loop.txt): the rigid-rotor X axis with a first-order
// amplifier, sampled with ZOH and one sample of computation delay, under paper A's PID read as
// a discrete PID. Uses zoh(StateSpace), frequency_response(StateSpace) and
// Pid::frequency_response exactly as the loop analysis of the compound controller will.
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "control/pid.hpp"
#include "control/state_space.hpp"

namespace ambd::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTs = 1e-4;

// States [x m, v m/s, i A]; input: current reference [A]; output x. m x'' = kx x + ki i,
// i' = ww (i_ref - i): paper A's Table 1 plus the reference model's amplifier (3640 rad/s).
StateSpace rotor_and_amplifier() {
  const double m = 25.98;
  const double kx = 2.8e6;
  const double ki = 416.0;
  const double ww = 3640.0;
  StateSpace p;
  p.A = Eigen::MatrixXd::Zero(3, 3);
  p.A(0, 1) = 1.0;
  p.A(1, 0) = kx / m;
  p.A(1, 2) = ki / m;
  p.A(2, 2) = -ww;
  p.B = Eigen::MatrixXd::Zero(3, 1);
  p.B(2, 0) = ww;
  p.C = Eigen::MatrixXd::Zero(1, 3);
  p.C(0, 0) = 1.0;
  p.D = Eigen::MatrixXd::Zero(1, 1);
  return p;
}

TEST(PaperAPidLoop, MarginsMatchTheReferenceModel) {
  const Pid pid(from_discrete_paper_a({.kp = 1.5,
                                       .ki = 0.001,
                                       .kd = 35.0,
                                       .alpha = 0.005,
                                       .ts_s = kTs,
                                       .input_cu_per_m = 4e4,
                                       .output_A_per_cu = 0.5}),
                kTs);
  const StateSpace plant = zoh(rotor_and_amplifier(), kTs);

  // Same grid as amb000_loop.py: 6000 log-spaced points from 1 rad/s to just below Nyquist.
  const int n = 6000;
  const double top = std::log10(kPi / kTs * 0.999);
  std::vector<double> w(n);
  std::vector<std::complex<double>> loop(n);
  for (int k = 0; k < n; ++k) {
    w[k] = std::pow(10.0, top * k / (n - 1));
    const std::complex<double> delay = std::polar(1.0, -w[k] * kTs);
    loop[k] = pid.frequency_response(w[k]) * delay * frequency_response(plant, w[k])(0, 0);
  }
  double crossover = 0.0;
  double phase_margin_deg = 0.0;
  double peak_sensitivity = 0.0;
  double peak_at = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    if (std::abs(loop[k]) >= 1.0 && std::abs(loop[k + 1]) < 1.0) {  // the last one wins
      crossover = w[k];
      phase_margin_deg = std::abs(std::arg(-loop[k])) * 180.0 / kPi;
    }
    const double s = 1.0 / std::abs(1.0 + loop[k]);
    if (s > peak_sensitivity) {
      peak_sensitivity = s;
      peak_at = w[k];
    }
  }
  // Reference: crossover 1075 rad/s, PM 39.8 deg, peak |S| 1.73 (4.7 dB) at 1643 rad/s.
  EXPECT_NEAR(crossover, 1075.0, 0.005 * 1075.0);
  EXPECT_NEAR(phase_margin_deg, 39.8, 0.2);
  EXPECT_NEAR(peak_sensitivity, 1.73, 0.01);
  EXPECT_NEAR(peak_at, 1643.0, 0.01 * 1643.0);
}

}  // namespace
}  // namespace ambd::control
