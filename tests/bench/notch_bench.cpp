// Per-period cost of the harmonic-suppression building blocks (one bearing plane at 10 kHz):
//   build/release/tests/bench/ambd_bench --benchmark_filter='Notch|AngleMemory'
#include <cmath>
#include <numbers>

#include <benchmark/benchmark.h>

#include "control/controllers/adaptive_notch.hpp"
#include "control/controllers/angle_memory.hpp"
#include "control/controllers/notch_divergence_monitor.hpp"

namespace {

using namespace ambd::control;
constexpr double kTs = 1e-4;
constexpr double kOmega = 2.0 * std::numbers::pi * 230.0;

void BM_AdaptiveNotchStep(benchmark::State& state) {
  AdaptiveNotch notch({kTs, 5.0, 0.3});
  double t = 0.0;
  for (auto _ : state) {
    const AdaptiveNotchOutput o = notch.step(std::cos(kOmega * t), std::sin(kOmega * t), kOmega);
    benchmark::DoNotOptimize(o);
    t += kTs;
  }
}
BENCHMARK(BM_AdaptiveNotchStep);

void BM_NotchDivergenceMonitorUpdate(benchmark::State& state) {
  NotchDivergenceParams p;
  p.dt_s = kTs;
  NotchDivergenceMonitor monitor(p);
  double x = 1.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(monitor.update({x, 0.5}));
    x += 1e-9;
  }
}
BENCHMARK(BM_NotchDivergenceMonitorUpdate);

// accumulate + previous(lead): the repetitive controller's memory per period, at a speed
// (state.range(0) Hz) that sets how many bins each sample writes.
template <std::size_t Taps>
void BM_AngleMemoryPeriod(benchmark::State& state) {
  AngleMemory<256, Taps> memory(0.999);
  const double omega = 2.0 * std::numbers::pi * static_cast<double>(state.range(0));
  double angle = 0.0;
  for (auto _ : state) {
    const double v = memory.accumulate(angle, std::cos(angle));
    benchmark::DoNotOptimize(v + memory.previous(4.0 * omega * kTs));
    angle += omega * kTs;
    if (angle > 1e6) angle = std::fmod(angle, 2.0 * std::numbers::pi);
  }
}
BENCHMARK(BM_AngleMemoryPeriod<8>)->Arg(23)->Arg(230)->Arg(400);
BENCHMARK(BM_AngleMemoryPeriod<4>)->Arg(230);

}  // namespace
