// Step-response figures against the closed-form response of a damped second-order system.
#include "control/design/step_response.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

// x(t) = 1 - e^{-z w t} (cos(wd t) + z / sqrt(1 - z^2) sin(wd t)): overshoot
// exp(-pi z / sqrt(1 - z^2)), peak at pi / wd.
std::vector<double> second_order(double zeta, double omega, double ts, int n, double x0,
                                 double step) {
  std::vector<double> x(static_cast<std::size_t>(n));
  const double wd = omega * std::sqrt(1 - zeta * zeta);
  for (int k = 0; k < n; ++k) {
    const double t = k * ts;
    const double r =
        1 - std::exp(-zeta * omega * t) *
                (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    x[static_cast<std::size_t>(k)] = x0 + step * r;
  }
  return x;
}

TEST(StepResponse, SecondOrderOvershootPeakAndSettling) {
  const double zeta = 0.3;
  const double omega = 100.0;
  const double ts = 1e-5;
  const std::vector<double> x = second_order(zeta, omega, ts, 100000, 2.0, -3.0);  // 1 s, down
  const StepResponseFigures f = step_response_figures(x, ts, -1.0, 0.02);
  EXPECT_DOUBLE_EQ(f.initial, 2.0);
  EXPECT_NEAR(f.final, -1.0, 1e-9);
  const double os = std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta));
  EXPECT_NEAR(f.overshoot, os, 1e-6);
  EXPECT_NEAR(f.peak, -1.0 - 3.0 * os, 1e-5);
  EXPECT_NEAR(f.steady_state_error, 0.0, 1e-9);
  // Settling into +-2 %: the envelope e^{-z w t} / sqrt(1 - z^2) = 0.02 bounds it from above,
  // and the last excursion beyond the band lies within one half period of that.
  const double envelope = -std::log(0.02 * std::sqrt(1 - zeta * zeta)) / (zeta * omega);
  const double half_period = std::numbers::pi / (omega * std::sqrt(1 - zeta * zeta));
  EXPECT_LE(f.settling_time_s, envelope + ts);
  EXPECT_GE(f.settling_time_s, envelope - half_period);
  EXPECT_GT(f.rise_time_s, 0.0);
  EXPECT_LT(f.rise_time_s, half_period);
}

TEST(StepResponse, StaticErrorNoOvershootAndDegenerateRecords) {
  // A first-order lag to 3 although 1 was commanded: 200 % steady-state error, no overshoot,
  // 10-90 % rise time ln(9) tau.
  const double tau = 0.01;
  const double ts = 1e-5;
  std::vector<double> x(100000);
  for (std::size_t k = 0; k < x.size(); ++k)
    x[k] = 3.0 * (1 - std::exp(-(static_cast<double>(k) * ts) / tau));
  const StepResponseFigures f = step_response_figures(x, ts, 1.0, 0.02);
  EXPECT_NEAR(f.steady_state_error, 2.0, 1e-9);
  EXPECT_EQ(f.overshoot, 0.0);
  EXPECT_NEAR(f.rise_time_s, std::log(9.0) * tau, 2 * ts);
  EXPECT_NEAR(f.settling_time_s, -std::log(0.02) * tau, 2 * ts);
  EXPECT_TRUE(std::isnan(step_response_figures(std::vector<double>{1.0}, ts, 2.0, 0.02).final));
  const std::vector<double> flat(100, 1.0);
  EXPECT_TRUE(std::isnan(step_response_figures(flat, ts, 2.0, 0.02).overshoot));
  // Still outside the band at the end: no settling time.
  std::vector<double> ramp(100);
  for (std::size_t k = 0; k < ramp.size(); ++k) ramp[k] = static_cast<double>(k);
  EXPECT_TRUE(std::isnan(step_response_figures(ramp, ts, 99.0, 0.02).settling_time_s));
}

}  // namespace
}  // namespace ambd::control
