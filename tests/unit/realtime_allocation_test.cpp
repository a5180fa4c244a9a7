// Everything marked "real-time safe" in this library's blocks is stepped 10^5 times under the
// allocation counter: not one heap allocation or release may happen.
#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "allocation_counter.hpp"
#include "control/controllers/pid.hpp"
#include "control/controllers/pid_controller.hpp"
#include "control/dsp/biquad.hpp"
#include "control/dsp/first_order.hpp"
#include "control/dsp/second_order_sections.hpp"
#include "control/dsp/transfer_function.hpp"

namespace ambd::control {
namespace {

constexpr int kSteps = 100000;
constexpr double kTs = 1e-4;

// Keeps the optimiser from discarding a value or an allocation.
template <class T>
void escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
}

// Inputs precomputed so the loops do nothing but step; a NaN now and then exercises the guards.
std::vector<double> inputs() {
  std::vector<double> x(1000);
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double t = static_cast<double>(k);
    x[k] = 1e-5 * std::sin(0.05 * t) + 2e-6 * std::cos(1.3 * t);
  }
  x[500] = std::nan("");
  return x;
}

TEST(AllocationCounter, SeesOperatorNewAndMalloc) {
  const test::AllocationCounter counter;
  auto boxed = std::make_unique<std::array<char, 64>>();
  escape(boxed.get());
  boxed.reset();
  EXPECT_EQ(counter.allocations(), 1u);
  EXPECT_EQ(counter.deallocations(), 1u);
  if (test::counts_malloc()) {
    void* p = std::malloc(32);
    escape(p);
    std::free(p);
    Eigen::MatrixXd m = Eigen::MatrixXd::Random(8, 8);  // Eigen heap memory goes through malloc
    escape(m.data());
    EXPECT_GE(counter.allocations(), 3u);
  } else {
    GTEST_SKIP() << "malloc is owned by a sanitizer here; only operator new is counted";
  }
}

TEST(RealtimeAllocation, PidStepTrackAndSetGainsDoNotAllocate) {
  PidGains g;
  g.kp_A_per_m = 3e4;
  g.ti_s = 0.15;
  g.td_s = 2.33e-3;
  g.tf_s = 1e-4;
  g.output_limit_A = 2.0;
  Pid euler(g, kTs);
  g.discretisation = PidDiscretisation::kTustin;
  g.derivative_on = DerivativeSource::kMeasurement;
  Pid tustin(g, kTs);
  PidGains other = g;
  other.kp_A_per_m = 2e4;
  const std::vector<double> x = inputs();
  double sum = 0.0;

  const test::AllocationCounter counter;
  for (int k = 0; k < kSteps; ++k) {
    const double e = x[static_cast<std::size_t>(k) % x.size()];
    sum += euler.step(e);
    sum += tustin.step(-e, e);
    if (k % 1000 == 0) {
      euler.track(0.5);
      (void)tustin.set_gains(k % 2000 == 0 ? g : other);
    }
    (void)pid_gains_problem(g, kTs);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(counter.deallocations(), 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(RealtimeAllocation, PidControllerStepDoesNotAllocate) {
  PidGains g;
  g.kp_A_per_m = 3e4;
  g.ti_s = 0.15;
  g.td_s = 2.33e-3;
  g.tf_s = 1e-4;
  g.output_limit_A = 2.0;
  PidController pid(4, g, kTs);
  Controller& controller = pid;
  const std::vector<double> x = inputs();
  Measurement m;
  const AxisArray reference{};
  AxisArray out{};
  double sum = 0.0;

  const test::AllocationCounter counter;
  for (int k = 0; k < kSteps; ++k) {
    for (std::size_t a = 0; a < kMaxAxes; ++a) {
      m.displacement_m[a] = x[(static_cast<std::size_t>(k) + 7 * a) % x.size()];
    }
    controller.step(m, reference, out);
    sum += out[0] + out[3];
    if (k % 5000 == 0) pid.track(out);
  }
  controller.reset();
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(counter.deallocations(), 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(RealtimeAllocation, FiltersDoNotAllocate) {
  const double pi = std::numbers::pi;
  const ContinuousTf mode({1.0},
                          {1.0 / std::pow(2.0 * pi * 300.0, 2), 0.02 / (2 * pi * 300.0), 1.0});
  SosFilter<4> sos = make_sos_filter<4>(zoh(mode, kTs));
  Biquad biquad({0.2, 0.1, 0.05, -1.2, 0.5});
  FirstOrderLowPass q(1e4, kTs, FirstOrderMethod::kTustinPrewarped);
  FirstOrderLowPass held(1e4, kTs, FirstOrderMethod::kZoh);
  LeadLag g2(500.0, 1e4, kTs);
  const std::vector<double> x = inputs();
  double sum = 0.0;

  const test::AllocationCounter counter;
  for (int k = 0; k < kSteps; ++k) {
    const double v = 1e5 * x[static_cast<std::size_t>(k) % x.size()];
    sum += sos.step(v) + biquad.step(v) + q.step(v) + held.step(v) + g2.step(v);
    if (k % 10000 == 0) {
      sos.settle(v);
      biquad.reset();
      (void)biquad.set_coefficients({0.2, 0.1, 0.05, -1.2, 0.5});
      q.settle(v);
    }
    sum += std::abs(sos.evaluate(std::polar(1.0, 0.1))) + std::abs(g2.frequency_response(100.0));
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(counter.deallocations(), 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace ambd::control
