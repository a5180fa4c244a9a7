#include "control/controllers/pid_controller.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;

PidGains gains(double kp) {
  PidGains g;
  g.kp_A_per_m = kp;
  g.ti_s = 0.1;
  g.td_s = 2e-3;
  g.tf_s = 2e-4;
  g.output_limit_A = 3.0;
  return g;
}

Measurement at(double t) {
  Measurement m;
  for (std::size_t a = 0; a < kMaxAxes; ++a) {
    m.displacement_m[a] = 1e-5 * std::sin(2000.0 * t + static_cast<double>(a));
  }
  return m;
}

TEST(PidController, EachAxisIsAnIndependentPidOnReferenceMinusDisplacement) {
  const std::vector<PidGains> per_axis{gains(1e4), gains(2e4), gains(3e4)};
  PidController controller(per_axis, kTs);
  EXPECT_EQ(controller.axes(), 3u);
  std::vector<Pid> expected;
  for (const PidGains& g : per_axis) expected.emplace_back(g, kTs);
  const AxisArray reference{2e-6, -1e-6, 0.0, 5.0};  // the 4th entry is past the axes
  for (int k = 0; k < 500; ++k) {
    const Measurement m = at(k * kTs);
    AxisArray out{};
    out[3] = 99.0;
    controller.step(m, reference, out);
    for (std::size_t a = 0; a < 3; ++a) {
      const double x = m.displacement_m[a];
      ASSERT_EQ(out[a], expected[a].step(reference[a] - x, x)) << "axis " << a;
    }
    ASSERT_EQ(out[3], 0.0);
  }
}

TEST(PidController, SameGainsResetAndTrack) {
  PidController controller(2, gains(2e4), kTs);
  EXPECT_EQ(controller.axes(), 2u);
  AxisArray out{};
  const AxisArray zero{};
  for (int k = 0; k < 100; ++k) controller.step(at(k * kTs), zero, out);
  EXPECT_NE(controller.axis(0).integral_A(), 0.0);
  // Bumpless: after track() an unchanged measurement gives exactly the tracked currents.
  const Measurement held = at(99 * kTs);
  const AxisArray applied{0.7, -1.1, 0.0, 0.0};
  controller.track(applied);
  controller.step(held, zero, out);
  EXPECT_NEAR(out[0], applied[0], 1e-12);
  EXPECT_NEAR(out[1], applied[1], 1e-12);
  controller.reset();
  EXPECT_EQ(controller.axis(0).integral_A(), 0.0);
  EXPECT_EQ(controller.axis(1).output_A(), 0.0);
}

TEST(PidController, BoundedCommandClampsAndReplacesNonFiniteByThePidsOwn) {
  PidController c(2, gains(1000.0), kTs);
  ASSERT_TRUE(c.set_bias({0.5, -0.25, 0.0, 0.0}));
  Measurement m;
  m.displacement_m = {1e-4, -2e-4, 0.0, 0.0};
  AxisArray out{};
  c.step(m, AxisArray{}, out);
  EXPECT_DOUBLE_EQ(c.bounded_command(0, 0.3, 1.0), 0.3);
  EXPECT_DOUBLE_EQ(c.bounded_command(0, 7.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(c.bounded_command(1, -7.0, 1.0), -1.0);
  EXPECT_DOUBLE_EQ(c.bounded_command(0, std::nan(""), 1.0), out[0]);
  EXPECT_DOUBLE_EQ(c.bounded_command(1, std::nan(""), 1.0), out[1]);
  EXPECT_DOUBLE_EQ(c.bounded_command(1, -HUGE_VAL, 1.0), -1.0);  // clamped, as any overflow
}

TEST(PidController, SetGainsPerAxisAndValidation) {
  PidController controller(2, gains(2e4), kTs);
  EXPECT_TRUE(controller.set_gains(1, gains(4e4)));
  EXPECT_EQ(controller.axis(1).gains().kp_A_per_m, 4e4);
  EXPECT_EQ(controller.axis(0).gains().kp_A_per_m, 2e4);
  EXPECT_FALSE(controller.set_gains(2, gains(4e4)));  // no such axis
  EXPECT_FALSE(controller.set_gains(0, gains(std::nan(""))));
  EXPECT_THROW(PidController(0, gains(1.0), kTs), std::invalid_argument);
  EXPECT_THROW(PidController(kMaxAxes + 1, gains(1.0), kTs), std::invalid_argument);
  EXPECT_THROW(PidController(2, gains(std::nan("")), kTs), std::invalid_argument);
}

TEST(PidController, NonFiniteMeasurementOnOneAxisLeavesTheOthers) {
  PidController controller(2, gains(2e4), kTs);
  AxisArray out{};
  const AxisArray zero{};
  Measurement m = at(0.0);
  controller.step(m, zero, out);
  const double held = out[0];
  m = at(kTs);
  m.displacement_m[0] = std::nan("");
  controller.step(m, zero, out);
  EXPECT_EQ(out[0], held);
  EXPECT_TRUE(std::isfinite(out[1]));
  EXPECT_EQ(controller.axis(0).rejected(), 1u);
  EXPECT_EQ(controller.axis(1).rejected(), 0u);
}

}  // namespace
}  // namespace ambd::control
