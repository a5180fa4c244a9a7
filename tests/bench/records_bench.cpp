// The cost of the records on the drain thread: an atomic counters save (two fsyncs), an event
// log fsync, and formatting a full trip capture (2.1 s at 10 kHz, two axes).
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "daemon/records/atomic_file.hpp"
#include "daemon/records/event_log.hpp"
#include "daemon/records/persistent_counters.hpp"
#include "daemon/records/trip_capture.hpp"

namespace {

namespace fs = std::filesystem;

fs::path bench_dir() {
  // Beside the build, not in /tmp: /tmp may be a tmpfs, where fsync costs nothing.
  const fs::path d = fs::current_path() / ("ambd_records_bench_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

void BM_SaveCountersAtomically(benchmark::State& state) {
  const fs::path p = bench_dir() / "counters.json";
  ambd::daemon::Counters c;
  for (auto _ : state) {
    ++c.starts;
    ambd::daemon::save_counters(p, c);
  }
  fs::remove_all(p.parent_path());
}
BENCHMARK(BM_SaveCountersAtomically)->Unit(benchmark::kMillisecond);

void BM_EventLogLineAndSync(benchmark::State& state) {
  const fs::path dir = bench_dir();
  {
    ambd::daemon::EventLog log(dir / "events.jsonl");
    const nlohmann::ordered_json fields = {{"from", "levitated"}, {"to", "landing"}};
    for (auto _ : state) {
      log.append(1.0, ambd::daemon::WallClock::now(), "transition", fields);
      log.sync();
    }
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_EventLogLineAndSync)->Unit(benchmark::kMillisecond);

void BM_TripCaptureCsv(benchmark::State& state) {
  std::vector<ambd::daemon::TelemetryRecord> records(21001);
  for (std::size_t k = 0; k < records.size(); ++k) {
    records[k].t_s = static_cast<double>(k) * 1e-4;
    records[k].seq = k;
    records[k].measurement.displacement_m = {1.234567e-5, -2.5e-6, 0.0, 0.0};
    records[k].current_ref_A = {0.7071, -0.3333, 0.0, 0.0};
  }
  for (auto _ : state) {
    const std::string csv = ambd::daemon::capture_csv(records, std::vector<std::string>{"x", "y"});
    benchmark::DoNotOptimize(csv.data());
  }
}
BENCHMARK(BM_TripCaptureCsv)->Unit(benchmark::kMillisecond);

}  // namespace
