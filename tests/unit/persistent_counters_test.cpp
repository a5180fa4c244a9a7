// Persistent counters: what the supervisor's events count, the file round trip, and a corrupt
// file refused (never silently reset).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "daemon/config/json_reader.hpp"
#include "daemon/records/persistent_counters.hpp"

namespace {

namespace fs = std::filesystem;
using ambd::daemon::Counters;
using ambd::daemon::CounterTracker;
using ambd::daemon::is_trip;
using ambd::supervisor::Event;
using ambd::supervisor::EventType;
using ambd::supervisor::Reason;
using ambd::supervisor::State;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ambd_counters_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d / name;
}

Event transition(double t_s, State from, State to, Reason reason) {
  Event e;
  e.t_s = t_s;
  e.type = EventType::kTransition;
  e.from = from;
  e.to = to;
  e.reason = reason;
  return e;
}

TEST(PersistentCounters, TripsAreAutomaticTransitionsIntoLandingOrFaulted) {
  EXPECT_TRUE(is_trip(transition(1, State::kLevitated, State::kLanding, Reason::kZoneD)));
  EXPECT_TRUE(is_trip(transition(1, State::kLevitated, State::kFaulted, Reason::kSensorFault)));
  EXPECT_TRUE(
      is_trip(transition(1, State::kLevitating, State::kLanding, Reason::kLevitationTimeout)));
  EXPECT_FALSE(is_trip(transition(1, State::kLevitated, State::kLanding, Reason::kLandCommand)));
  EXPECT_FALSE(is_trip(transition(1, State::kLanding, State::kFaulted, Reason::kLandingComplete)));
  EXPECT_FALSE(
      is_trip(transition(1, State::kCompensating, State::kFallback, Reason::kNotchDiverged)));
  Event alarm = transition(1, State::kLevitated, State::kLevitated, Reason::kZoneD);
  alarm.type = EventType::kAlarmRaised;
  EXPECT_FALSE(is_trip(alarm));
}

TEST(PersistentCounters, OperatorLandingCountsStartLandingAndLevitatedTime) {
  CounterTracker t(Counters{});
  EXPECT_TRUE(
      t.on_event(transition(1.0, State::kIdle, State::kLevitating, Reason::kLevitateCommand)));
  EXPECT_FALSE(t.on_event(
      transition(1.5, State::kLevitating, State::kLevitated, Reason::kLevitationComplete)));
  EXPECT_TRUE(t.counters().airborne);
  EXPECT_FALSE(
      t.on_event(transition(4.0, State::kLevitated, State::kLanding, Reason::kLandCommand)));
  EXPECT_TRUE(
      t.on_event(transition(4.25, State::kLanding, State::kIdle, Reason::kLandingComplete)));
  const Counters& c = t.counters();
  EXPECT_EQ(c.starts, 1u);
  EXPECT_EQ(c.landings, 1u);
  EXPECT_EQ(c.touchdowns, 0u);
  EXPECT_EQ(c.trips, 0u);
  EXPECT_FALSE(c.airborne);
  EXPECT_DOUBLE_EQ(c.levitated_s, 3.25);
}

TEST(PersistentCounters, TripLandingAndCoilsOffTripCountDifferently) {
  Counters before;
  before.levitated_s = 100.0;
  before.starts = 7;
  CounterTracker t(before);
  // Zone D -> trip landing -> faulted on the ramp's end: a trip, a (soft) landing.
  (void)t.on_event(transition(0.0, State::kIdle, State::kLevitating, Reason::kLevitateCommand));
  (void)t.on_event(transition(2.0, State::kLevitated, State::kLanding, Reason::kZoneD));
  (void)t.on_event(transition(2.5, State::kLanding, State::kFaulted, Reason::kLandingComplete));
  (void)t.on_event(transition(3.0, State::kFaulted, State::kIdle, Reason::kResetCommand));
  // Sensor fault: coils off at once with the rotor up: a trip and a touchdown.
  (void)t.on_event(transition(4.0, State::kIdle, State::kLevitating, Reason::kLevitateCommand));
  (void)t.on_event(transition(5.0, State::kLevitated, State::kFaulted, Reason::kSensorFault));
  const Counters& c = t.counters();
  EXPECT_EQ(c.starts, 9u);
  EXPECT_EQ(c.trips, 2u);
  EXPECT_EQ(c.landings, 1u);
  EXPECT_EQ(c.touchdowns, 1u);
  EXPECT_DOUBLE_EQ(c.levitated_s, 100.0 + 2.5 + 1.0);
}

TEST(PersistentCounters, ADegradedLandingIsATripAndATouchdown) {
  // One axis uncontrolled on the way down (a drop, if it was y): counted as a touchdown, not
  // as a landing, so the touchdown bearings' wear is not under-counted.
  CounterTracker t(Counters{});
  (void)t.on_event(transition(0.0, State::kIdle, State::kLevitating, Reason::kLevitateCommand));
  EXPECT_TRUE(t.on_event(
      transition(2.0, State::kLevitated, State::kDegradedLanding, Reason::kAxisSensorFault)));
  EXPECT_TRUE(t.on_event(
      transition(2.3, State::kDegradedLanding, State::kFaulted, Reason::kLandingComplete)));
  const Counters& c = t.counters();
  EXPECT_EQ(c.trips, 1u);
  EXPECT_EQ(c.landings, 0u);
  EXPECT_EQ(c.touchdowns, 1u);
  EXPECT_DOUBLE_EQ(c.levitated_s, 2.3);
}

TEST(PersistentCounters, ForcedStopAndCrashInTheAirAreTouchdowns) {
  CounterTracker t(Counters{});
  (void)t.on_event(transition(1.0, State::kIdle, State::kLevitating, Reason::kLevitateCommand));
  t.accrue(61.0);  // the periodic save while levitated
  EXPECT_DOUBLE_EQ(t.counters().levitated_s, 60.0);
  EXPECT_TRUE(t.counters().airborne);  // what a crash now would leave in the file
  const Counters saved_in_air = t.counters();
  EXPECT_TRUE(t.finish(61.5));
  EXPECT_EQ(t.counters().touchdowns, 1u);
  EXPECT_DOUBLE_EQ(t.counters().levitated_s, 60.5);
  EXPECT_FALSE(t.finish(62.0));  // once

  const CounterTracker after_crash(saved_in_air);
  EXPECT_TRUE(after_crash.crashed_in_air());
  EXPECT_EQ(after_crash.counters().touchdowns, 1u);
  EXPECT_FALSE(after_crash.counters().airborne);
  EXPECT_DOUBLE_EQ(after_crash.counters().levitated_s, 60.0);
}

TEST(PersistentCounters, FileRoundTrip) {
  const fs::path p = scratch("counters.json");
  EXPECT_FALSE(ambd::daemon::load_counters(p).has_value());
  Counters c;
  c.levitated_s = 12345.678;
  c.starts = 42;
  c.landings = 40;
  c.touchdowns = 1;
  c.trips = 3;
  c.airborne = true;
  ambd::daemon::save_counters(p, c);
  const auto back = ambd::daemon::load_counters(p);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, c);
}

TEST(PersistentCounters, CorruptFileIsRefusedNamingIt) {
  const fs::path p = scratch("corrupt.json");
  ambd::daemon::save_counters(p, Counters{});
  std::string text;
  {
    std::ifstream in(p);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Truncated (what a non-atomic write would leave after a crash).
  std::ofstream(p) << text.substr(0, text.size() / 2);
  try {
    (void)ambd::daemon::load_counters(p);
    FAIL() << "a truncated counters file loaded";
  } catch (const ambd::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("refusing to start"), std::string::npos) << e.what();
  }
  // Well-formed JSON with a bad value: named with its key.
  std::ofstream(p) << "{\"format\": \"ambd-counters-1\", \"levitated_s\": 1, \"levitated_h\": 0,\n"
                      " \"starts\": -3, \"landings\": 0, \"touchdowns\": 0, \"trips\": 0,\n"
                      " \"airborne\": false}\n";
  try {
    (void)ambd::daemon::load_counters(p);
    FAIL() << "a negative count loaded";
  } catch (const ambd::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("starts"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(":2:"), std::string::npos) << e.what();
  }
}

}  // namespace
