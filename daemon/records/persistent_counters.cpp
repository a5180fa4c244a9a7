#include "daemon/records/persistent_counters.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "daemon/config/json_reader.hpp"
#include "daemon/records/atomic_file.hpp"
#include "daemon/records/state_file.hpp"

namespace ambd::daemon {
namespace {

constexpr const char* kFormat = "ambd-counters-1";

std::uint64_t count(config::ObjectReader& r, std::string_view key) {
  return static_cast<std::uint64_t>(r.integer(key, 0, std::numeric_limits<long>::max()));
}

}  // namespace

nlohmann::ordered_json to_json(const Counters& c) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  j["format"] = kFormat;
  j["levitated_s"] = c.levitated_s;
  j["levitated_h"] = c.levitated_s / 3600.0;  // for a reader; levitated_s is the record
  j["starts"] = c.starts;
  j["landings"] = c.landings;
  j["touchdowns"] = c.touchdowns;
  j["trips"] = c.trips;
  j["airborne"] = c.airborne;
  return j;
}

std::optional<Counters> load_counters(const std::filesystem::path& path) {
  Counters c;
  const bool found = read_state_file(
      path, "the counters", kFormat,
      "the counters file is corrupt; refusing to start rather than reset the counts: restore "
      "it, or move it aside to start from 0",
      [&](config::ObjectReader& r) {
        c.levitated_s = r.number("levitated_s", config::kNonNegative);
        (void)r.number("levitated_h", config::kNonNegative);
        c.starts = count(r, "starts");
        c.landings = count(r, "landings");
        c.touchdowns = count(r, "touchdowns");
        c.trips = count(r, "trips");
        c.airborne = r.boolean("airborne");
      });
  if (!found) return std::nullopt;
  return c;
}

void save_counters(const std::filesystem::path& path, const Counters& c) {
  write_file_atomically(path, to_json(c).dump(2) + "\n");
}

bool is_trip(const supervisor::Event& e) noexcept {
  using supervisor::Reason;
  using supervisor::State;
  if (e.type != supervisor::EventType::kTransition) return false;
  if (e.to != State::kLanding && e.to != State::kDegradedLanding && e.to != State::kFaulted) {
    return false;
  }
  return !supervisor::is_command(e.reason) && e.reason != Reason::kLandingComplete &&
         e.reason != Reason::kNone;
}

CounterTracker::CounterTracker(const Counters& loaded) : c_(loaded) {
  if (c_.airborne) {
    crashed_in_air_ = true;
    ++c_.touchdowns;
    c_.airborne = false;
  }
}

void CounterTracker::accrue(double t_s) {
  if (!c_.airborne) return;
  c_.levitated_s += std::max(0.0, t_s - since_t_s_);
  since_t_s_ = std::max(since_t_s_, t_s);
}

void CounterTracker::land(double t_s) {
  accrue(t_s);
  c_.airborne = false;
}

bool CounterTracker::on_event(const supervisor::Event& e) {
  using supervisor::State;
  if (e.type != supervisor::EventType::kTransition) return false;
  bool changed = false;
  if (is_trip(e)) {
    ++c_.trips;
    changed = true;
  }
  if (e.from == State::kIdle && e.to == State::kLevitating) {
    ++c_.starts;
    c_.airborne = true;
    since_t_s_ = e.t_s;
    changed = true;
  } else if (c_.airborne && (e.to == State::kIdle || e.to == State::kFaulted)) {
    // Coils off: either the landing ramp reached the touchdown position, or a trip cut them.
    const bool landed =
        e.from == State::kLanding && e.reason == supervisor::Reason::kLandingComplete;
    land(e.t_s);
    if (!landed) ++c_.touchdowns;
    if (landed) ++c_.landings;
    changed = true;
  }
  return changed;
}

bool CounterTracker::finish(double t_s) {
  if (!c_.airborne) return false;
  land(t_s);
  ++c_.touchdowns;
  return true;
}

}  // namespace ambd::daemon
