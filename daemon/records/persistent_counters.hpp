#pragma once
// Counters of the machine's life that persist across restarts (<state_dir>/counters.json):
// levitated time, starts, landings, touchdowns, trips. Saved atomically (atomic_file.hpp) on
// every change and every minute while levitated, so a crash loses at most a minute of
// levitated time and never a count. A file that cannot be read is not reset: loading throws,
// and the daemon refuses to start (exit 2) naming the file (docs/daemon.md, "Records").
#include <cstdint>
#include <filesystem>
#include <optional>

#include <nlohmann/json.hpp>

#include "supervisor/event.hpp"

namespace ambd::daemon {

struct Counters {
  double levitated_s = 0.0;      ///< time with the coils on (levitating .. landing) [s]
  std::uint64_t starts = 0;      ///< levitations started (idle -> levitating)
  std::uint64_t landings = 0;    ///< landing ramps completed (to idle, or to faulted after a trip)
  std::uint64_t touchdowns = 0;  ///< drops: coils off with the rotor up (trip, forced stop, crash)
  std::uint64_t trips = 0;       ///< automatic trips (to landing or faulted)
  /// The coils were on when this was saved: found at start, the last run ended in the air.
  bool airborne = false;
  friend bool operator==(const Counters&, const Counters&) = default;
};

[[nodiscard]] nlohmann::ordered_json to_json(const Counters& c);

/// The counters in path; nothing if the file does not exist. Throws config::ConfigError naming
/// the file (and line) if it exists but is not a complete, valid counters file.
[[nodiscard]] std::optional<Counters> load_counters(const std::filesystem::path& path);
/// Atomically replaces path. Throws std::system_error.
void save_counters(const std::filesystem::path& path, const Counters& c);

/// True for a transition that is an automatic trip: into landing or faulted, caused by a
/// monitor (zone D, saturation, sensor fault, overrun streak, levitation timeout), not by a
/// command nor by the end of a landing.
[[nodiscard]] bool is_trip(const supervisor::Event& e) noexcept;

/// Keeps the counters from the supervisor's events (loop clock, in order).
class CounterTracker {
 public:
  /// A saved airborne flag is a run that ended in the air: counted here as a touchdown.
  explicit CounterTracker(const Counters& loaded);

  /// True if a count changed (worth saving now).
  bool on_event(const supervisor::Event& e);
  /// Moves the levitated time up to t_s (loop clock) into the counters.
  void accrue(double t_s);
  /// The loop has stopped at t_s: if the coils were still on, they were opened with the rotor
  /// up (a forced stop): a touchdown. True if so.
  bool finish(double t_s);

  [[nodiscard]] const Counters& counters() const noexcept { return c_; }
  [[nodiscard]] bool crashed_in_air() const noexcept { return crashed_in_air_; }

 private:
  void land(double t_s);

  Counters c_;
  double since_t_s_ = 0.0;  // levitated time is accrued up to here
  bool crashed_in_air_ = false;
};

}  // namespace ambd::daemon
