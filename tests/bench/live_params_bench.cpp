// The live parameter path's two times (issue 11, section 7): the validation of a change over the
// theta schedule's 10 speeds and the present one (off the RT thread; goal <= 200 ms), and from an
// accepted change (written to the loop's mailbox) to the loop taking it at a period start, with
// the loop on its own thread on real deadlines (goal: median <= 1 ms, p99 <= 5 ms). The second
// reports its median and p99 as counters (median_us, p99_us, max_us) over all its iterations.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "daemon/config/daemon_config.hpp"
#include "daemon/config/live_param_validation.hpp"
#include "daemon/config/live_params.hpp"
#include "daemon/rig/monotonic_clock.hpp"
#include "daemon/rig/sim_rig.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "supervisor/supervisor.hpp"
#include "tests/repo_path.hpp"

namespace {

using namespace ambd;

daemon::DaemonConfig compound_config() {
  return daemon::load_daemon_config(ambd::test::repo_path("config/ambd_compound.json"));
}

void BM_ValidateOverTheSchedule(benchmark::State& state) {
  const daemon::DaemonConfig cfg = compound_config();
  const supervisor::Supervisor sup(cfg.supervisor);
  const double ts = 1.0 / cfg.loop.rate_hz;
  const config::LiveParamValidator validator(*cfg.plant, *cfg.controller,
                                             cfg.computation_delay_samples, ts, sup.schedule());
  const config::LiveParams proposed =
      config::patched(config::live_params_of(*cfg.controller, cfg.loop.limiter, ts),
                      {{"repetitive", {{"gain_A_per_A", 0.008}}}});
  std::size_t checks = 0;
  for (auto _ : state) {
    const config::ParamValidation v = validator.validate(proposed, 200.0);
    checks = v.checks.size();
    benchmark::DoNotOptimize(v.accepted);
  }
  state.counters["speeds"] = static_cast<double>(checks);
}
// Process CPU time: the speeds run on threads of their own (live_param_validation.cpp).
BENCHMARK(BM_ValidateOverTheSchedule)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_AcceptedChangeToInEffect(benchmark::State& state) {
  daemon::DaemonConfig cfg = compound_config();
  const double ts = 1.0 / cfg.loop.rate_hz;
  const config::LiveParams base = config::live_params_of(*cfg.controller, cfg.loop.limiter, ts);
  daemon::SimRig rig(std::move(cfg.plant), ts);
  supervisor::Supervisor sup(cfg.supervisor);
  auto commands = std::make_unique<daemon::CommandQueue>();
  auto events = std::make_unique<daemon::EventQueue>();
  auto telemetry = std::make_unique<daemon::TelemetryRing>();
  auto status = std::make_unique<daemon::StatusBox>();
  auto params = std::make_unique<daemon::LoopParamsBox>();
  daemon::RtLoop loop(
      rig, *cfg.controller, sup, cfg.loop,
      daemon::LoopChannels{*commands, *events, *telemetry, *status, nullptr, params.get()});
  std::atomic<bool> stop{false};
  std::thread rt([&] { loop.run(stop); });
  std::vector<double> latency_s;
  std::uint64_t revision = 0;
  for (auto _ : state) {
    config::LiveParams next = base;
    next.gains.rc_gain_A_per_A = (revision % 2 == 0) ? 0.008 : 0.0101;
    const daemon::LoopParams lp = config::loop_params(next, ++revision, 0.0);
    const double written_s = daemon::monotonic_s();
    params->write(lp);
    // The loop's status says when it took it (published within 10 ms).
    daemon::LoopStatus s;
    for (;;) {
      (void)status->try_read(s);
      if (s.params_revision == revision) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      daemon::TelemetryRecord r;
      while (telemetry->try_pop(r)) {
      }
      daemon::LoopEvent e;
      while (events->try_pop(e)) {
      }
    }
    const double taken_s = s.params_taken_s - written_s;
    latency_s.push_back(taken_s);
    state.SetIterationTime(std::max(taken_s, 0.0));
  }
  stop.store(true);
  rt.join();
  std::sort(latency_s.begin(), latency_s.end());
  const auto at = [&](double q) {
    return latency_s[std::min(latency_s.size() - 1,
                              static_cast<std::size_t>(q * static_cast<double>(latency_s.size())))];
  };
  state.counters["median_us"] = at(0.5) * 1e6;
  state.counters["p99_us"] = at(0.99) * 1e6;
  state.counters["max_us"] = latency_s.back() * 1e6;
}
BENCHMARK(BM_AcceptedChangeToInEffect)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(300);

}  // namespace
