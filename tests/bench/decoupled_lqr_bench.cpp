// One period of paper B's decoupling controller (observer, LQR, inverse with its guard,
// amplifier inverse, shadow PID), fed with samples recorded from a closed-loop run of model B
// (a 20 um x step with noise), so that the branches and values are those of real operation.
#include <vector>

#include <benchmark/benchmark.h>

#include "control/controllers/decoupled_lqr_controller.hpp"
#include "control/design/decoupled_lqr_design.hpp"
#include "control/plant/model_b.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;

PidGains paper_b_pid() {
  PidGains g;
  g.kp_A_per_m = 3285.714285714286;
  g.ti_s = 142.85714285714286;
  g.td_s = 0.0037;
  g.tf_s = 0.00026;
  g.output_limit_A = 2.0;
  return g;
}

DecoupledLqrParams params(LqrForm form, double disturbance_bandwidth_rad_s) {
  DecoupledLqrParams p;
  p.form = form;
  p.disturbance_bandwidth_rad_s = disturbance_bandwidth_rad_s;
  return p;
}

std::vector<Measurement> recorded_run(const DecoupledLqrParams& p) {
  plant::ModelBParams mp;
  mp.noise = {0.05e-6, 2e-3};
  plant::ModelBPlant plant(mp, 1);
  (void)plant.place_rotor_in_equilibrium(0.0, 0.0);
  DecoupledLqrController c =
      make_decoupled_lqr_controller(p, paper_b_pid(), {0.0, 0.17, 0.0, 0.0}, kTs);
  std::vector<Measurement> samples;
  AxisArray command{};
  AxisArray applied{};
  for (int k = 0; k < 4000; ++k) {
    const Measurement m = plant.sample();
    samples.push_back(m);
    const AxisArray ref{k >= 1000 ? 20e-6 : 0.0, 0.0, 0.0, 0.0};
    c.step(m, ref, command);
    plant.step(kTs, applied);
    applied = command;
  }
  return samples;
}

void run(benchmark::State& state, LqrForm form, double disturbance_bandwidth_rad_s) {
  const DecoupledLqrParams p = params(form, disturbance_bandwidth_rad_s);
  const std::vector<Measurement> samples = recorded_run(p);
  DecoupledLqrController c =
      make_decoupled_lqr_controller(p, paper_b_pid(), {0.0, 0.17, 0.0, 0.0}, kTs);
  AxisArray out{};
  std::size_t k = 0;
  for (auto _ : state) {
    const AxisArray ref{k >= 1000 ? 20e-6 : 0.0, 0.0, 0.0, 0.0};
    c.step(samples[k], ref, out);
    benchmark::DoNotOptimize(out);
    if (++k == samples.size()) k = 0;
  }
}

void BM_DecoupledLqrStep(benchmark::State& state) {
  run(state, LqrForm::kDiscrete, 0.0);
}
BENCHMARK(BM_DecoupledLqrStep);

void BM_DecoupledLqrStepWithDisturbanceObserver(benchmark::State& state) {
  run(state, LqrForm::kDiscrete, 300.0);
}
BENCHMARK(BM_DecoupledLqrStepWithDisturbanceObserver);

void BM_DecoupledLqrStepContinuousForm(benchmark::State& state) {
  run(state, LqrForm::kContinuous, 0.0);
}
BENCHMARK(BM_DecoupledLqrStepContinuousForm);

}  // namespace
}  // namespace ambd::control
