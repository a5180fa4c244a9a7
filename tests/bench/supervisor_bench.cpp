// One period of the supervisor while compensating on four axes (the busiest state: zones,
// speed, schedule lookup, alarms), and while levitating (the ramp).
#include <cmath>
#include <numbers>

#include <benchmark/benchmark.h>

#include "supervisor/supervisor.hpp"

namespace ambd::supervisor {
namespace {

constexpr double kTs = 1e-4;

SupervisorConfig bench_config() {
  SupervisorConfig c;
  c.axes = 4;
  for (int i = 0; i <= 14; ++i) {
    c.compensation.theta_schedule.push_back({50.0 + 25.0 * i, -2.4 + 0.16 * i});
  }
  return c;
}

// Drives a fresh supervisor to compensating at 200 Hz; returns the clock.
double to_compensating(Supervisor& sup, SupervisorInputs& in) {
  in.measurement.displacement_m = {0.0, -250e-6, 0.0, -250e-6};
  in.command = OperatorCommand::levitate();
  long k = 0;
  Decision d = sup.update(0.0, in);
  in.command.reset();
  while (d.state != State::kLevitated) {
    in.measurement.displacement_m = d.position_ref_m;
    d = sup.update(static_cast<double>(++k) * kTs, in);
  }
  in.measurement.speed_hz = 200.0;
  in.speed_valid = true;
  in.command = OperatorCommand::enable_compensation();
  d = sup.update(static_cast<double>(++k) * kTs, in);
  in.command.reset();
  return static_cast<double>(k) * kTs;
}

void BM_SupervisorUpdateCompensating(benchmark::State& state) {
  Supervisor sup(bench_config());
  SupervisorInputs in;
  double t = to_compensating(sup, in);
  for (auto _ : state) {
    t += kTs;
    const double w = 2.0 * std::numbers::pi * 200.0 * t;
    in.measurement.displacement_m = {5e-6 * std::cos(w), 5e-6 * std::sin(w), 4e-6 * std::cos(w),
                                     4e-6 * std::sin(w)};
    in.measurement.speed_hz = 200.0 + 10.0 * std::sin(t);
    const Decision d = sup.update(t, in);
    benchmark::DoNotOptimize(d);
  }
  if (sup.state() != State::kCompensating) state.SkipWithError("left compensating");
}
BENCHMARK(BM_SupervisorUpdateCompensating);

void BM_SupervisorUpdateLevitating(benchmark::State& state) {
  Supervisor sup(bench_config());
  SupervisorInputs in;
  double t = 0.0;
  for (auto _ : state) {
    if (sup.state() != State::kLevitating) {
      state.PauseTiming();
      sup = Supervisor(bench_config());
      in.measurement.displacement_m = {0.0, -250e-6, 0.0, -250e-6};
      in.command = OperatorCommand::levitate();
      t = 0.0;
      state.ResumeTiming();
    }
    t += kTs;
    const Decision d = sup.update(t, in);
    in.command.reset();
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_SupervisorUpdateLevitating);

}  // namespace
}  // namespace ambd::supervisor
