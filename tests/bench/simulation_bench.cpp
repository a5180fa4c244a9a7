// Simulated seconds per wall second of the whole closed loop (plant + controller + recording) at
// 10 kHz, per plant model, through the same code path as `ambd simulate`.
#include <benchmark/benchmark.h>

#include "daemon/sim/scenario.hpp"
#include "daemon/sim/simulator.hpp"
#include "tests/repo_path.hpp"

namespace {

void BM_SimulateScenario(benchmark::State& state, const char* path) {
  double sim_s = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    ambd::sim::Scenario s = ambd::sim::load_scenario(ambd::test::repo_path(path));
    state.ResumeTiming();
    const ambd::sim::SimulationResult r = ambd::sim::run_scenario(s);
    if (!r.ok) state.SkipWithError(r.reason.c_str());
    sim_s += r.sim_time_s;
  }
  // Reported as a rate: simulated seconds per wall second = the real-time factor.
  state.counters["realtime_factor"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_SimulateScenario, model_a_pid_200hz, "config/scenarios/paper_a_pid_200hz.json")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SimulateScenario, model_b_pid_step20,
                  "config/scenarios/paper_b_pid_step_20um.json")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SimulateScenario, model_c_pid_200hz, "config/scenarios/model_c_pid_200hz.json")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
