#include "control/dsp/state_space.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "control/dsp/polynomial.hpp"
#include "control/dsp/transfer_function.hpp"

namespace ambd::control {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

// Two undamped oscillators x'' = -w_i^2 x + u_i side by side: a 2-input, 2-output model whose
// ZOH discretisation is known in closed form.
StateSpace two_oscillators(double w1, double w2) {
  StateSpace sys;
  sys.A = Eigen::MatrixXd::Zero(4, 4);
  sys.A(0, 1) = 1.0;
  sys.A(1, 0) = -w1 * w1;
  sys.A(2, 3) = 1.0;
  sys.A(3, 2) = -w2 * w2;
  sys.B = Eigen::MatrixXd::Zero(4, 2);
  sys.B(1, 0) = 1.0;
  sys.B(3, 1) = 1.0;
  sys.C = Eigen::MatrixXd::Zero(2, 4);
  sys.C(0, 0) = 1.0;
  sys.C(1, 2) = 1.0;
  sys.D = Eigen::MatrixXd::Zero(2, 2);
  return sys;
}

TEST(StateSpace, ZohOfOscillatorsMatchesClosedForm) {
  const double w1 = 2.0 * kPi * 50.0;
  const double w2 = 2.0 * kPi * 310.0;
  const double ts = 1e-4;
  const StateSpace d = zoh(two_oscillators(w1, w2), ts);
  EXPECT_TRUE(d.discrete());
  EXPECT_EQ(d.ts_s, ts);
  for (int i = 0; i < 2; ++i) {
    const double w = i == 0 ? w1 : w2;
    const int o = 2 * i;
    const double c = std::cos(w * ts);
    const double s = std::sin(w * ts);
    EXPECT_NEAR(d.A(o, o), c, 1e-14);
    EXPECT_NEAR(d.A(o, o + 1), s / w, 1e-17);
    EXPECT_NEAR(d.A(o + 1, o), -w * s, 1e-11);
    EXPECT_NEAR(d.A(o + 1, o + 1), c, 1e-14);
    EXPECT_NEAR(d.B(o, i), (1.0 - c) / (w * w), 1e-20);
    EXPECT_NEAR(d.B(o + 1, i), s / w, 1e-17);
    EXPECT_EQ(d.B(o, 1 - i), 0.0);  // no coupling appears
  }
}

TEST(StateSpace, IntegratorZohIsExactEvenThoughASingular) {
  StateSpace sys;
  sys.A = Eigen::MatrixXd::Zero(1, 1);
  sys.B = Eigen::MatrixXd::Constant(1, 1, 2.0);
  sys.C = Eigen::MatrixXd::Constant(1, 1, 1.0);
  sys.D = Eigen::MatrixXd::Zero(1, 1);
  const StateSpace d = zoh(sys, 0.01);
  EXPECT_DOUBLE_EQ(d.A(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(d.B(0, 0), 0.02);
}

TEST(StateSpace, FrequencyResponseEqualsTransferFunction) {
  const ContinuousTf h({2.0, 30.0, 7e4}, poly::multiply({1.0, 40.0, 4e5}, {1.0, 900.0}));
  const StateSpace c = to_state_space(h);
  const double ts = 2e-4;
  const StateSpace d = zoh(c, ts);
  const DiscreteTf hd = zoh(h, ts);
  for (double w : {0.5, 300.0, 632.0, 2000.0, 9000.0}) {
    const Complex want_c = h.frequency_response(w);
    EXPECT_LT(std::abs(frequency_response(c, w)(0, 0) - want_c), 1e-12 * std::abs(want_c));
    const Complex want_d = hd.frequency_response(w);
    EXPECT_LT(std::abs(frequency_response(d, w)(0, 0) - want_d), 1e-10 * std::abs(want_d));
  }
}

TEST(StateSpace, CanonicalFormKeepsFeedthroughOfBiproperTf) {
  const ContinuousTf h({3.0, 1.0}, {1.0, 2.0});  // (3s + 1)/(s + 2) = 3 - 5/(s + 2)
  const StateSpace sys = to_state_space(h);
  EXPECT_DOUBLE_EQ(sys.D(0, 0), 3.0);
  EXPECT_DOUBLE_EQ(sys.A(0, 0), -2.0);
  EXPECT_DOUBLE_EQ(sys.C(0, 0), -5.0);
  const Complex s(0.5, 4.0);
  EXPECT_LT(std::abs(evaluate(sys, s)(0, 0) - h.evaluate(s)), 1e-14);
}

TEST(StateSpace, MimoResponseIsBlockDiagonal) {
  const double w1 = 100.0;
  const double w2 = 700.0;
  const StateSpace sys = two_oscillators(w1, w2);
  const double w = 300.0;
  const Eigen::MatrixXcd g = frequency_response(sys, w);
  ASSERT_EQ(g.rows(), 2);
  ASSERT_EQ(g.cols(), 2);
  EXPECT_NEAR(g(0, 0).real(), 1.0 / (w1 * w1 - w * w), 1e-18);
  EXPECT_NEAR(g(1, 1).real(), 1.0 / (w2 * w2 - w * w), 1e-18);
  EXPECT_EQ(std::abs(g(0, 1)), 0.0);
  EXPECT_EQ(std::abs(g(1, 0)), 0.0);
}

TEST(StateSpace, RejectsInconsistentModels) {
  StateSpace sys = two_oscillators(1.0, 2.0);
  sys.C = Eigen::MatrixXd::Zero(2, 3);
  EXPECT_THROW(validate(sys), std::invalid_argument);
  EXPECT_THROW((void)frequency_response(sys, 1.0), std::invalid_argument);
  const StateSpace d = zoh(two_oscillators(1.0, 2.0), 0.1);
  EXPECT_THROW((void)zoh(d, 0.1), std::invalid_argument);
  EXPECT_THROW((void)to_discrete_tf(d), std::invalid_argument);  // 2 x 2, not SISO
  EXPECT_THROW((void)to_discrete_tf(two_oscillators(1.0, 2.0)), std::invalid_argument);
}

}  // namespace
}  // namespace ambd::control
