// Trip captures and the records the daemon's drain keeps: the capture ring, the CSV, and the
// whole path from a trip event in the drain to the CSV file the event log names.
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "allocation_counter.hpp"
#include "daemon/records/records.hpp"
#include "daemon/records/trip_capture.hpp"

namespace {

namespace fs = std::filesystem;
using ambd::daemon::LoopEvent;
using ambd::daemon::LoopStatus;
using ambd::daemon::Records;
using ambd::daemon::RecordsConfig;
using ambd::daemon::TelemetryRecord;
using ambd::daemon::TripCapture;
using ambd::supervisor::Event;
using ambd::supervisor::EventType;
using ambd::supervisor::Reason;
using ambd::supervisor::State;

constexpr double kRateHz = 10000.0;
const std::vector<std::string> kAxisNames{"x", "y"};

fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ambd_trip_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Period k of a made-up run: every signal a known function of k.
TelemetryRecord record(std::uint64_t k) {
  TelemetryRecord r;
  r.t_s = static_cast<double>(k) / kRateHz;
  r.seq = k;
  r.measurement.displacement_m = {1e-6 * static_cast<double>(k % 1000), -2e-6, 0.0, 0.0};
  r.measurement.current_A = {0.5, 0.25 * static_cast<double>(k % 3), 0.0, 0.0};
  r.current_ref_A = {0.001 * static_cast<double>(k % 500), -1.0, 0.0, 0.0};
  r.measurement.speed_hz = 100.0;
  r.state = k < 5000 ? State::kLevitating : State::kLevitated;
  return r;
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

LoopEvent transition(double t_s, State from, State to, Reason reason) {
  LoopEvent e;
  e.kind = LoopEvent::Kind::kSupervisor;
  e.t_s = t_s;
  e.event.t_s = t_s;
  e.event.type = EventType::kTransition;
  e.event.from = from;
  e.event.to = to;
  e.event.reason = reason;
  return e;
}

double monotonic_s() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

TEST(TripCapture, HeaderNamesTheSignalsAsAReportDoes) {
  EXPECT_EQ(ambd::daemon::capture_csv_header(kAxisNames),
            "t_s,seq,x,y,i_ref_x,i_ref_y,i_x,i_y,speed_hz,angle_rad,once_per_rev,state,mode\n");
}

TEST(TripCapture, RingKeepsTheNewestAndPushDoesNotAllocate) {
  TripCapture c(kRateHz, 0.5, 0.1);
  // The span plus one telemetry ring's worth of margin.
  EXPECT_EQ(c.capacity(), 6001u + ambd::daemon::kTelemetryCapacity);
  const std::uint64_t total = 3 * c.capacity() + 17;
  const ambd::test::AllocationCounter counter;
  for (std::uint64_t k = 0; k < total; ++k) c.push(record(k));
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(c.size(), c.capacity());
  EXPECT_DOUBLE_EQ(c.newest_t_s(), record(total - 1).t_s);
  const double to_s = record(total - 1).t_s;
  const auto w = c.window(to_s - 0.6, to_s);
  ASSERT_FALSE(w.empty());
  EXPECT_EQ(w.back().seq, total - 1);
  // Every record of the window, in order, none missing.
  EXPECT_NEAR(static_cast<double>(w.size()), 6001.0, 1.0);
  EXPECT_EQ(ambd::daemon::missing_periods(w), 0u);
  // Older than the ring holds: gone.
  EXPECT_TRUE(c.window(0.0, record(total - c.capacity() - 1).t_s).empty());
}

TEST(TripCapture, CsvRowsCarryTheRecordsValues) {
  std::vector<TelemetryRecord> rs{record(7), record(8), record(10)};
  const std::string csv = ambd::daemon::capture_csv(rs, kAxisNames);
  std::istringstream in(csv);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(row, "0.0007000,7,7e-06,-2e-06,0.007,-1,0.5,0.25,100,0,0,levitating,off");
  EXPECT_EQ(ambd::daemon::missing_periods(rs), 1u);  // 9 dropped
}

TEST(Records, TripInTheDrainWritesTheCaptureTheEventLogNames) {
  const fs::path dir = scratch_dir("drain");
  RecordsConfig cfg;
  cfg.log_dir = (dir / "log").string();
  cfg.state_dir = (dir / "state").string();
  cfg.trip_capture_s = 2.0;
  cfg.trip_capture_after_s = 0.1;
  constexpr double kTrip_s = 2.5;
  {
    Records records(cfg, kRateHz, kAxisNames, "test-config.json");
    LoopStatus status;
    status.running = true;
    status.clock_origin_s = monotonic_s() - 3.0;
    // The daemon's drain: every 20 ms of loop time, the events then the telemetry, then the
    // batch is closed with the status.
    const std::uint64_t periods = 30000;  // 3 s
    std::uint64_t k = 0;
    for (double batch_end_s = 0.02; k < periods; batch_end_s += 0.02) {
      const double from_s = static_cast<double>(k) / kRateHz;
      auto in_batch = [&](double t) { return t >= from_s && t < batch_end_s; };
      if (in_batch(0.1)) {
        records.on_event(
            transition(0.1, State::kIdle, State::kLevitating, Reason::kLevitateCommand));
      }
      if (in_batch(0.5)) {
        records.on_event(
            transition(0.5, State::kLevitating, State::kLevitated, Reason::kLevitationComplete));
      }
      if (in_batch(kTrip_s)) {
        records.on_event(transition(kTrip_s, State::kLevitated, State::kLanding, Reason::kZoneD));
        status.events_dropped = 3;  // lost in the same burst
      }
      if (in_batch(2.8)) {
        records.on_event(
            transition(2.8, State::kLanding, State::kFaulted, Reason::kLandingComplete));
      }
      for (; k < periods && static_cast<double>(k) / kRateHz < batch_end_s; ++k) {
        records.on_telemetry(record(k));
      }
      status.t_s = static_cast<double>(k - 1) / kRateHz;
      records.after_batch(status);
    }
    status.state = State::kFaulted;
    records.finish(status, 0);
    EXPECT_EQ(records.counters().starts, 1u);
    EXPECT_EQ(records.counters().trips, 1u);
    EXPECT_EQ(records.counters().landings, 1u);
    EXPECT_EQ(records.counters().touchdowns, 0u);
    EXPECT_NEAR(records.counters().levitated_s, 2.7, 1e-9);
  }

  // The event log: JSON lines; the trip's names the capture.
  std::string capture;
  bool saw_lost = false, saw_capture_line = false;
  const auto lines = lines_of(dir / "log" / "events.jsonl");
  ASSERT_GE(lines.size(), 6u);
  for (const std::string& line : lines) {
    const auto j = nlohmann::json::parse(line);
    ASSERT_TRUE(j.contains("t_s") && j.contains("time") && j.contains("type")) << line;
    if (j.value("trip", false)) {
      EXPECT_EQ(j["reason"], "zone_d") << line;
      EXPECT_DOUBLE_EQ(j["t_s"].get<double>(), kTrip_s);
      capture = j["capture"].get<std::string>();
    }
    if (j["type"] == "events_lost") {
      EXPECT_EQ(j["count"], 3) << line;
      saw_lost = true;
    }
    if (j["type"] == "trip_capture") {
      EXPECT_EQ(j["file"], capture) << line;
      EXPECT_EQ(j["missing_periods"], 0) << line;
      saw_capture_line = true;
    }
  }
  EXPECT_EQ(nlohmann::json::parse(lines.front())["type"], "daemon_start");
  EXPECT_EQ(nlohmann::json::parse(lines.back())["type"], "daemon_stop");
  EXPECT_TRUE(saw_lost);
  EXPECT_TRUE(saw_capture_line);
  ASSERT_FALSE(capture.empty());
  EXPECT_EQ(capture.rfind("trip-", 0), 0u) << capture;
  EXPECT_NE(capture.find("-zone_d.csv"), std::string::npos) << capture;

  // The capture: 2 s before to 0.1 s after the trip, every period, values as recorded.
  const auto rows = lines_of(dir / "log" / capture);
  ASSERT_GT(rows.size(), 1u);
  EXPECT_EQ(rows[0] + "\n", ambd::daemon::capture_csv_header(kAxisNames));
  std::vector<TelemetryRecord> expected;
  for (std::uint64_t k = 0; k < 30000; ++k) {
    const TelemetryRecord r = record(k);
    if (r.t_s >= kTrip_s - 2.0 && r.t_s <= kTrip_s + 0.1) expected.push_back(r);
  }
  ASSERT_EQ(rows.size() - 1, expected.size());
  EXPECT_NEAR(static_cast<double>(expected.size()), 21001.0, 1.0);
  const std::string csv = ambd::daemon::capture_csv(expected, kAxisNames);
  std::string file_text;
  {
    std::ifstream in(dir / "log" / capture);
    file_text.assign(std::istreambuf_iterator<char>(in), {});
  }
  EXPECT_EQ(file_text, csv);
  // The counters file agrees with what the tracker counted.
  const auto saved = ambd::daemon::load_counters(dir / "state" / "counters.json");
  ASSERT_TRUE(saved.has_value());
  EXPECT_EQ(saved->trips, 1u);
  EXPECT_FALSE(saved->airborne);
}

TEST(Records, ParameterChangesPersistAndReload) {
  const fs::path dir = scratch_dir("params");
  RecordsConfig cfg;
  cfg.log_dir = (dir / "log").string();
  cfg.state_dir = (dir / "state").string();
  {
    Records records(cfg, kRateHz, kAxisNames, "c.json");
    EXPECT_FALSE(records.params().loaded_from_file());
    EXPECT_TRUE(records.record_param_change({{"controller", {{"kp", 1.5}, {"kd", 0.002}}}}));
    EXPECT_TRUE(records.record_param_change({{"controller", {{"kp", 1.75}}}}));
  }
  const Records again(cfg, kRateHz, kAxisNames, "c.json");
  ASSERT_TRUE(again.params().loaded_from_file());
  const nlohmann::json p = again.params().params();
  EXPECT_DOUBLE_EQ(p["controller"]["kp"].get<double>(), 1.75);
  EXPECT_DOUBLE_EQ(p["controller"]["kd"].get<double>(), 0.002);
  int changes = 0;
  for (const std::string& line : lines_of(dir / "log" / "events.jsonl")) {
    if (nlohmann::json::parse(line)["type"] == "param_change") ++changes;
  }
  EXPECT_EQ(changes, 2);

  // A corrupt parameters file stops the next start, naming it.
  std::ofstream(dir / "state" / "params.json") << "{\"format\": \"ambd-params-1\", \"params\": {";
  try {
    const Records broken(cfg, kRateHz, kAxisNames, "c.json");
    FAIL() << "a corrupt params.json was accepted";
  } catch (const ambd::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("params.json"), std::string::npos) << e.what();
  }
}

TEST(Records, DirectoriesFromCommandLineThenEnvironmentThenConfig) {
  RecordsConfig c;
  c.log_dir = "cfg/log";
  c.state_dir = "cfg/state";
  RecordsConfig a = c;
  ambd::daemon::apply_directory_overrides(a, "", "", nullptr, nullptr);
  EXPECT_EQ(a.log_dir, "cfg/log");
  EXPECT_EQ(a.state_dir, "cfg/state");
  RecordsConfig b = c;
  ambd::daemon::apply_directory_overrides(b, "", "", "/var/log/ambd:/var/log/other",
                                          "/var/lib/ambd");
  EXPECT_EQ(b.log_dir, "/var/log/ambd");
  EXPECT_EQ(b.state_dir, "/var/lib/ambd");
  RecordsConfig d = c;
  ambd::daemon::apply_directory_overrides(d, "cli/log", "cli/state", "/var/log/ambd", "");
  EXPECT_EQ(d.log_dir, "cli/log");
  EXPECT_EQ(d.state_dir, "cli/state");
}

}  // namespace
