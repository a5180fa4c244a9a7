// One period of paper A's PID in SI units: one axis, and the four-axis PidController.
#include <cmath>

#include <benchmark/benchmark.h>

#include "control/controllers/pid.hpp"
#include "control/controllers/pid_controller.hpp"

#include "../unit/paper_a_compound_params.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;

PidGains paper_a_gains() {
  return test::paper_a_pid_gains();
}

void BM_PidStep(benchmark::State& state) {
  Pid pid(paper_a_gains(), kTs);
  double x = 1e-6;
  for (auto _ : state) {
    // A small signal that keeps the PID out of saturation; the dependency stops hoisting.
    const double u = pid.step(-x, x);
    x = 1e-6 * std::sin(u) + 1e-6;
    benchmark::DoNotOptimize(u);
  }
}
BENCHMARK(BM_PidStep);

void BM_PidControllerStep4Axes(benchmark::State& state) {
  PidController c(4, paper_a_gains(), kTs);
  Measurement m;
  m.displacement_m = {1e-6, -2e-6, 0.5e-6, 3e-6};
  const AxisArray ref{};
  AxisArray out{};
  for (auto _ : state) {
    c.step(m, ref, out);
    m.displacement_m[0] = 1e-6 + 1e-9 * out[0];
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_PidControllerStep4Axes);

}  // namespace
}  // namespace ambd::control
