#include "daemon/records/event_log.hpp"

#include <fcntl.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <system_error>

#include "daemon/records/system_error.hpp"

namespace ambd::daemon {
namespace {

// Broken-down UTC time and the microseconds of t.
std::tm utc_of(WallClock::time_point t, long& micros) {
  const auto us =
      std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count();
  auto secs = static_cast<std::time_t>(us / 1'000'000);
  micros = static_cast<long>(us % 1'000'000);
  if (micros < 0) {
    micros += 1'000'000;
    --secs;
  }
  std::tm tm{};
  gmtime_r(&secs, &tm);
  return tm;
}

}  // namespace

std::string iso8601_utc(WallClock::time_point t) {
  long micros = 0;
  const std::tm tm = utc_of(t, micros);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%06ldZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, micros);
  return buf;
}

std::string compact_utc(WallClock::time_point t) {
  long micros = 0;
  const std::tm tm = utc_of(t, micros);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d%02d%02dT%02d%02d%02d.%03ldZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, micros / 1000);
  return buf;
}

double round_ns(double t_s) noexcept {
  return std::round(t_s * 1e9) / 1e9;
}

std::string_view to_string(LoopNotice notice) noexcept {
  switch (notice) {
    case LoopNotice::kNone:
      return "none";
    case LoopNotice::kNonFiniteCommand:
      return "non_finite_command";
    case LoopNotice::kRigReadFailed:
      return "rig_read_failed";
    case LoopNotice::kRigWriteFailed:
      return "rig_write_failed";
    case LoopNotice::kOverrun:
      return "overrun";
    case LoopNotice::kClockFailed:
      return "clock_failed";
    case LoopNotice::kThetaOverrideEnded:
      return "theta_override_ended";
    case LoopNotice::kParamsRefused:
      return "params_refused";
  }
  return "invalid";
}

std::string_view runout_event_type(LoopEvent::Kind kind) noexcept {
  switch (kind) {
    case LoopEvent::Kind::kRunoutCalibrated:
      return "runout_calibrated";
    case LoopEvent::Kind::kRunoutCalibrationUnsettled:
      return "runout_calibration_unsettled";
    case LoopEvent::Kind::kRunoutCalibrationAborted:
      return "runout_calibration_aborted";
    case LoopEvent::Kind::kSupervisor:
    case LoopEvent::Kind::kReply:
    case LoopEvent::Kind::kNotice:
      break;
  }
  return "loop_event";
}

nlohmann::ordered_json fields_of(const supervisor::Event& e) {
  nlohmann::ordered_json f = nlohmann::ordered_json::object();
  // One vocabulary with the simulator's report: a transition goes from -> to, any other
  // event happens in a state.
  if (e.type == supervisor::EventType::kTransition) {
    f["from"] = supervisor::to_string(e.from);
    f["to"] = supervisor::to_string(e.to);
  } else {
    f["state"] = supervisor::to_string(e.from);
  }
  f["reason"] = supervisor::to_string(e.reason);
  if (e.command != supervisor::Reason::kNone) f["command"] = supervisor::to_string(e.command);
  f["value"] = e.value;
  return f;
}

nlohmann::ordered_json fields_of(const supervisor::CommandReply& r) {
  nlohmann::ordered_json f = nlohmann::ordered_json::object();
  f["id"] = r.id;
  f["command"] = supervisor::to_string(r.type);
  f["accepted"] = r.accepted;
  f["reason"] = supervisor::to_string(r.reason);
  return f;
}

EventLog::EventLog(std::filesystem::path path) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw_system_error("open", path_);
}

EventLog::~EventLog() {
  try {
    sync();
  } catch (const std::system_error&) {
    // Nothing left to tell it to: the caller's last sync() reported it.
  }
  if (fd_ >= 0) (void)::close(fd_);
}

void EventLog::append(double t_s, WallClock::time_point time, std::string_view type,
                      const nlohmann::ordered_json& fields) {
  nlohmann::ordered_json line = nlohmann::ordered_json::object();
  line["t_s"] = round_ns(t_s);
  line["time"] = iso8601_utc(time);
  line["type"] = type;
  for (const auto& [key, value] : fields.items()) line[key] = value;
  // Replace, not throw, on invalid UTF-8 (a path, say): a record is worth more than its bytes.
  std::string text = line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  const std::lock_guard lock(mutex_);
  buffer_ += text;
  buffer_ += '\n';
  ++lines_;
}

void EventLog::flush_locked() {
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      buffer_.erase(0, done);
      throw_system_error("write", path_);
    }
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void EventLog::flush() {
  const std::lock_guard lock(mutex_);
  flush_locked();
}

void EventLog::sync() {
  const std::lock_guard lock(mutex_);
  const auto started = std::chrono::steady_clock::now();
  flush_locked();
  if (::fsync(fd_) != 0) throw_system_error("fsync", path_);
  const double took_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (took_s > max_sync_s_) max_sync_s_ = took_s;
}

std::uint64_t EventLog::lines() const {
  const std::lock_guard lock(mutex_);
  return lines_;
}

double EventLog::max_sync_s() const {
  const std::lock_guard lock(mutex_);
  return max_sync_s_;
}

}  // namespace ambd::daemon
