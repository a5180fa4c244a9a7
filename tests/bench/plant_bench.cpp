// One control period (10 kHz, default sub-steps) of the built-in plants, with every
// disturbance on. Goal of the closed loop: >= 200x real time at 10 kHz, so a plant step
// must stay well under ~1.5 us.
#include <array>
#include <cmath>

#include <benchmark/benchmark.h>

#include "control/plant/point_mass_plant.hpp"
#include "control/plant/rigid_rotor_plant.hpp"

namespace ambd::plant {
namespace {

constexpr double kTs = 1e-4;
// A PD on each axis keeps the rotor levitated (the case a closed loop spends its time in):
// stiffness k_i Kp = 2 k_x, damping ratio ~0.5 on the single-plane mass, plus the current
// that carries the weight. It costs a few flops per axis, nothing next to the plant.
constexpr double kKp_A_m = 2.0 * 2.8e6 / 416.0;
constexpr double kKd_A_s_m = 20.5;

std::vector<RunoutHarmonic> paper_runout() {
  return {{1, 0.20e-6, 0.0}, {3, 0.157e-6, 0.0}, {5, 0.090e-6, 0.0}};
}

struct Pd {
  std::array<double, 4> previous{};
  std::array<double, 4> weight_A{};
  AxisArray operator()(const AxisArray& x, std::size_t axes) {
    AxisArray ref{};
    for (std::size_t k = 0; k < axes; ++k) {
      ref[k] = weight_A[k] - kKp_A_m * x[k] - kKd_A_s_m * (x[k] - previous[k]) / kTs;
      previous[k] = x[k];
    }
    return ref;
  }
};

template <class P>
void levitated(benchmark::State& state, P& p, Pd pd, bool through_sensors) {
  p.set_speed_hz(200.0);
  AxisArray x{};
  for (int k = 0; k < 20000; ++k) {  // 2 s: lift off the ring and settle
    p.step(kTs, pd(x, p.axes()));
    x = p.sample().displacement_m;
  }
  std::vector<double> sig(p.signal_names().size());
  for (auto _ : state) {
    p.step(kTs, pd(x, p.axes()));
    if (through_sensors) {
      x = p.sample().displacement_m;
    } else {
      p.signals(sig);  // the true displacements lead the signal list
      for (std::size_t k = 0; k < p.axes(); ++k) x[k] = sig[k];
    }
  }
  if (!p.finite() || std::abs(x[1]) > 50e-6) state.SkipWithError("not levitated");
  state.counters["touchdowns"] = p.touchdowns();
}

PointMassParams model_a() {
  PointMassParams params;
  params.unbalance_eccentricity_m = 1.33e-6;
  params.runout = paper_runout();
  params.noise = {5e-8, 2e-3};
  params.sub_steps = default_sub_steps(kTs);
  return params;
}

RigidRotorParams model_c() {
  RigidRotorParams params;
  params.unbalance_eccentricity_m = 1.33e-6;
  params.runout = paper_runout();
  params.noise = {5e-8, 2e-3};
  params.sub_steps = default_sub_steps(kTs);
  return params;
}

Pd pd_a() {
  const PointMassParams p = model_a();
  Pd pd;
  pd.weight_A[1] = p.mass_kg * p.gravity_m_s2 / p.k_i_N_A;
  return pd;
}

Pd pd_c() {
  const RigidRotorParams p = model_c();
  Pd pd;
  pd.weight_A[1] = pd.weight_A[3] = 0.5 * p.mass_kg * p.gravity_m_s2 / p.bearings[0].k_i_N_A;
  return pd;
}

// step() plus signals() (true state to the PD).
void BM_ModelA_Step(benchmark::State& state) {
  PointMassPlant p(model_a(), 1);
  levitated(state, p, pd_a(), false);
}
BENCHMARK(BM_ModelA_Step);

// step() plus sample() (runout and noise to the PD): what the simulator does per period.
void BM_ModelA_StepAndSample(benchmark::State& state) {
  PointMassPlant p(model_a(), 1);
  levitated(state, p, pd_a(), true);
}
BENCHMARK(BM_ModelA_StepAndSample);

void BM_ModelC_Step(benchmark::State& state) {
  RigidRotorPlant p(model_c(), 1);
  levitated(state, p, pd_c(), false);
}
BENCHMARK(BM_ModelC_Step);

void BM_ModelC_StepAndSample(benchmark::State& state) {
  RigidRotorPlant p(model_c(), 1);
  levitated(state, p, pd_c(), true);
}
BENCHMARK(BM_ModelC_StepAndSample);

// Resting on both rings at speed: contact force and friction at every stage (worst case).
void BM_ModelC_StepOnTheRings(benchmark::State& state) {
  RigidRotorPlant p(model_c(), 1);
  p.set_speed_hz(200.0);
  for (auto _ : state) p.step(kTs, {});
  benchmark::DoNotOptimize(p.state());
}
BENCHMARK(BM_ModelC_StepOnTheRings);

}  // namespace
}  // namespace ambd::plant
