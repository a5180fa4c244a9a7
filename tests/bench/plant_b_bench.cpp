// One control period (10 kHz, 4 RK4 sub-steps) of model B, paper B's nonlinear hybrid bearing:
// the bearing force of eqs (3)-(6) is evaluated at every RK4 stage (16 times a period).
#include <array>
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "control/plant/model_b.hpp"

namespace ambd::plant {
namespace {

constexpr double kTs = 1e-4;

// The paper's PID read as PD (its integral, Ti = 143 s, is idle over a benchmark), on the
// sensed displacement with the equilibrium currents as bias: Kp = 6.9 k_s K_G = 3286 A/m,
// Td = 3.7 ms, Tf = 0.26 ms (config/controllers/pid_paper_b.json). A few flops per axis.
struct Pd {
  AxisArray bias_A{};
  AxisArray previous_e{};
  AxisArray d{};
  AxisArray operator()(const AxisArray& x_m) {
    constexpr double kKp = 3285.714285714286, kTd = 0.0037, kTf = 0.00026;
    AxisArray out{};
    for (std::size_t a = 0; a < 2; ++a) {
      const double e = -x_m[a];
      d[a] = (kTf * d[a] + kTd * (e - previous_e[a])) / (kTf + kTs);
      previous_e[a] = e;
      out[a] = bias_A[a] + kKp * (e + d[a]);
    }
    return out;
  }
};

void levitated(benchmark::State& state, const ModelBParams& params, double speed_hz) {
  ModelBPlant p(params, 5);
  if (!p.place_rotor_in_equilibrium(0.0, 0.0)) {
    state.SkipWithError("no equilibrium");
    return;
  }
  Pd pd;
  pd.bias_A = {p.state()(2), p.state()(5), 0.0, 0.0};
  p.set_speed_hz(speed_hz);
  AxisArray x{};
  for (int k = 0; k < 5000; ++k) {  // settle
    p.step(kTs, pd(x));
    x = p.sample().displacement_m;
  }
  for (auto _ : state) {
    p.step(kTs, pd(x));
    x = p.sample().displacement_m;
    benchmark::DoNotOptimize(x);
  }
  if (!p.finite() || std::abs(x[1]) > 50e-6) state.SkipWithError("not levitated");
  state.counters["touchdowns"] = p.touchdowns();
}

// paper_b.json's defaults: gravity, noise, no unbalance, no runout, no spin.
void BM_ModelBStep(benchmark::State& state) {
  ModelBParams params;
  params.noise = {0.05e-6, 2e-3};
  levitated(state, params, 0.0);
}
BENCHMARK(BM_ModelBStep);

// Everything on: spinning at 200 Hz with unbalance, three runout harmonics, noise, a
// magnetic-centre offset and a passive stiffness.
void BM_ModelBStepAllDisturbances(benchmark::State& state) {
  ModelBParams params;
  params.noise = {0.05e-6, 2e-3};
  params.runout = {{1, 0.20e-6, 0.0}, {3, 0.157e-6, 0.0}, {5, 0.090e-6, 0.0}};
  params.unbalance_eccentricity_m = 0.5e-6;
  params.bearing.magnetic_centre_x_m = 10e-6;
  params.bearing.magnetic_centre_y_m = -10e-6;
  params.bearing.passive_stiffness_N_per_m = 0.3e6;
  levitated(state, params, 200.0);
}
BENCHMARK(BM_ModelBStepAllDisturbances);

}  // namespace
}  // namespace ambd::plant
