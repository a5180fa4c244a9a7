// One period of paper A's compound controller (PID + repetitive control + adaptive notch +
// stiffness compensation with feed-forward + runout subtraction + divergence monitors) on four
// axes (two bearing planes), compensating at 200 Hz:
//   build/release/tests/bench/ambd_bench --benchmark_filter=Compound
#include <array>
#include <cmath>
#include <numbers>

#include <benchmark/benchmark.h>

#include "control/controllers/compound_controller.hpp"
#include "control/controllers/pid.hpp"

#include "../unit/paper_a_compound_params.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;

CompoundControllerParams four_axis_params() {
  CompoundControllerParams p = test::paper_a_compound_params();
  p.axes = 4;
  p.bearing_mix_own = 0.5 * (1.0 + 0.123 / 0.168);
  p.bearing_mix_other = 0.5 * (1.0 - 0.123 / 0.168);
  p.monitor.amplitude_limit = 1e-3;
  p.rc_delay_s = 0.0;
  p.rc_ramp_s = 0.0;
  p.rc_forgetting_1x = 0.99;
  // The measured signals are not a closed loop (the current does not follow the command), so
  // the notch may drift: keep compensating, the cost of the compensating step is what counts.
  p.fallback_on_divergence = false;
  return p;
}

void BM_CompoundControllerStep4Axes(benchmark::State& state) {
  CompoundController c(four_axis_params());
  RunoutTable table = c.runout_table();
  for (std::size_t a = 0; a < 4; ++a) (void)table.set_sine(a, 0, 0.2e-6, 0.0);
  (void)c.load_runout_table(table);
  (void)c.enable_compensation();
  // One revolution of measurements at 200 Hz (50 samples), precomputed so that the loop
  // measures the controller, not the signal generator.
  const double speed_hz = 200.0;
  constexpr int kSamples = 50;
  std::array<Measurement, kSamples> rev{};
  for (int k = 0; k < kSamples; ++k) {
    const double phase = 2.0 * std::numbers::pi * speed_hz * k * kTs;
    Measurement& m = rev[static_cast<std::size_t>(k)];
    m.speed_hz = speed_hz;
    m.angle_rad = std::fmod(phase, 2.0 * std::numbers::pi);
    for (std::size_t a = 0; a < 4; ++a) {
      const double shift = (a % 2 == 0 ? 0.0 : -0.5 * std::numbers::pi);
      m.displacement_m[a] = 1.3e-6 * std::cos(phase + shift) + 0.16e-6 * std::sin(3.0 * phase);
      m.current_A[a] = 0.18 * std::cos(phase + shift + 0.4);
    }
  }
  const AxisArray ref{};
  AxisArray out{};
  std::size_t k = 0;
  for (auto _ : state) {
    c.step(rev[k], ref, out);
    benchmark::DoNotOptimize(out);
    k = k + 1 == kSamples ? 0 : k + 1;
  }
  if (!c.compensating()) state.SkipWithError("dropped to PID during the run");
}
BENCHMARK(BM_CompoundControllerStep4Axes);

}  // namespace
}  // namespace ambd::control
