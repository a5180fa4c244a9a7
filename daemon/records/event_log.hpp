#pragma once
// The daemon's event log: one JSON object per line (JSON Lines), appended to
// <log_dir>/events.jsonl by non-RT threads only. Each line starts with
//   "t_s" (the loop clock [s]), "time" (UTC wall clock, ISO 8601, microseconds), "type"
// followed by the type's fields (docs/daemon.md, "Event log"). Lines are buffered and written
// with write(2) at flush(); sync() also fsyncs, for the lines that must survive a power loss
// (trips, shutdown). Thread-safe (a mutex: the RT thread never calls it).
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "daemon/rt/event_queue.hpp"

namespace ambd::daemon {

using WallClock = std::chrono::system_clock;

/// "2026-12-13T07:30:00.123456Z".
[[nodiscard]] std::string iso8601_utc(WallClock::time_point t);
/// "20261213T073000.123Z", for file names.
[[nodiscard]] std::string compact_utc(WallClock::time_point t);

/// t_s to the nanosecond: the loop clock is a difference of timespecs, its last digits are
/// noise that only makes the lines longer.
[[nodiscard]] double round_ns(double t_s) noexcept;

/// "non_finite_command", "rig_read_failed", "rig_write_failed", "overrun", "none".
[[nodiscard]] std::string_view to_string(LoopNotice notice) noexcept;

/// The line type of a runout-calibration event: "runout_calibrated",
/// "runout_calibration_unsettled", "runout_calibration_aborted" ("loop_event" for another kind).
[[nodiscard]] std::string_view runout_event_type(LoopEvent::Kind kind) noexcept;

/// The fields of a supervisor event's line (type: to_string(EventType)): from, to
/// (transitions), reason, command (if any), value.
[[nodiscard]] nlohmann::ordered_json fields_of(const supervisor::Event& e);
/// The fields of a command reply's line (type "command_reply"): id, command, accepted, reason.
[[nodiscard]] nlohmann::ordered_json fields_of(const supervisor::CommandReply& r);

class EventLog {
 public:
  /// Opens path for appending (creating it, and not its directory). Throws std::system_error.
  explicit EventLog(std::filesystem::path path);
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;
  /// Writes and fsyncs what is buffered (errors are swallowed here: call sync() to see them).
  ~EventLog();

  /// Buffers one line: t_s, time, type, then fields (an object) in their order.
  void append(double t_s, WallClock::time_point time, std::string_view type,
              const nlohmann::ordered_json& fields = nlohmann::ordered_json::object());
  /// write(2)s the buffered lines. Throws std::system_error.
  void flush();
  /// flush(), then fsync(2). Throws std::system_error.
  void sync();

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  /// Lines appended since open.
  [[nodiscard]] std::uint64_t lines() const;
  /// The longest flush + fsync seen [s].
  [[nodiscard]] double max_sync_s() const;

 private:
  void flush_locked();

  std::filesystem::path path_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  std::string buffer_;
  std::uint64_t lines_ = 0;
  double max_sync_s_ = 0.0;
};

}  // namespace ambd::daemon
