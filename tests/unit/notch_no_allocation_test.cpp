// The harmonic-suppression building blocks marked "real-time safe" are stepped 10^5 times under
// the allocation counter (allocation_counter.hpp, identical to the one on the blocks branch):
// not one heap allocation or release may happen.
#include <cmath>
#include <complex>
#include <memory>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control/controllers/adaptive_notch.hpp"
#include "control/controllers/angle_memory.hpp"
#include "control/controllers/notch_divergence_monitor.hpp"

namespace ambd::control {
namespace {

constexpr int kSteps = 100000;
constexpr double kTs = 1e-4;

template <class T>
void escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
}

TEST(HarmonicSuppressionRealtime, CounterSeesAnAllocation) {
  const test::AllocationCounter counter;
  auto boxed = std::make_unique<double>(1.0);
  escape(boxed.get());
  boxed.reset();
  EXPECT_GE(counter.allocations(), 1u);
}

TEST(HarmonicSuppressionRealtime, NotchMonitorAndMemoryDoNotAllocate) {
  AdaptiveNotch notch({kTs, 5.0, 0.3});
  NotchDivergenceParams mp;
  mp.dt_s = kTs;
  mp.drift_floor_per_s = 1e-6;
  mp.amplitude_limit = 1.0;
  NotchDivergenceMonitor monitor(mp);
  auto memory = std::make_unique<AngleMemory<>>(0.999);  // 12 kB: not on the test's stack
  std::vector<double> speed(1000);
  for (std::size_t k = 0; k < speed.size(); ++k) {
    speed[k] = 2.0 * std::numbers::pi * (230.0 + 0.01 * static_cast<double>(k));
  }

  const test::AllocationCounter counter;
  double angle = 0.0;
  double sink = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    const double omega = speed[static_cast<std::size_t>(k) % speed.size()];
    const double t = k * kTs;
    const double u1 = k == 5000 ? std::nan("") : 1e-5 * std::cos(omega * t);
    const AdaptiveNotchOutput o = notch.step(u1, 1e-5 * std::sin(omega * t), omega);
    monitor.update(notch.rotor_frame_estimate());
    const double v = memory->accumulate(angle, o.e1);
    sink += v + memory->previous(4.0 * omega * kTs) + o.x2 + notch.amplitude();
    if (k == 50000) {
      notch.set_theta(-0.2);
      notch.set_eps(8.0);
      memory->set_forgetting(0.998);
    }
    angle += omega * kTs;
  }
  escape(&sink);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(counter.deallocations(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(notch.rejected(), 1u);
}

}  // namespace
}  // namespace ambd::control
