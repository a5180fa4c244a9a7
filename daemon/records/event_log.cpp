#include "daemon/records/event_log.hpp"

#include <fcntl.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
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
    case LoopNotice::kRigAmpFault:
      return "rig_amp_fault";
    case LoopNotice::kRigEmergency:
      return "rig_emergency";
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

EventLog::EventLog(std::filesystem::path path, std::size_t max_buffered)
    : path_(std::move(path)), max_buffered_(max_buffered) {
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

namespace {

std::string line_text(double t_s, WallClock::time_point time, std::string_view type,
                      const nlohmann::ordered_json& fields) {
  nlohmann::ordered_json line = nlohmann::ordered_json::object();
  line["t_s"] = round_ns(t_s);
  line["time"] = iso8601_utc(time);
  line["type"] = type;
  for (const auto& [key, value] : fields.items()) line[key] = value;
  // Replace, not throw, on invalid UTF-8 (a path, say): a record is worth more than its bytes.
  std::string text = line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  text += '\n';
  return text;
}

}  // namespace

void EventLog::append(double t_s, WallClock::time_point time, std::string_view type,
                      const nlohmann::ordered_json& fields) {
  const std::string text = line_text(t_s, time, type, fields);
  const std::lock_guard lock(mutex_);
  if (buffer_.size() + text.size() > max_buffered_) {
    // The disk has refused the buffer for a while: this line is lost, and counted.
    ++health_.lines_lost;
    ++lost_while_failing_;
    publish_health_locked();
    return;
  }
  buffer_ += text;
  ++lines_;
  buffered_bytes_.store(buffer_.size(), std::memory_order_relaxed);
}

void EventLog::failed_locked(int err) {
  ++health_.write_errors;
  ++errors_while_failing_;
  health_.last_errno = err;
  if (health_.failing) return;
  health_.failing = true;
  failing_since_ = std::chrono::steady_clock::now();
  std::fprintf(stderr,
               "<3>ambd: event log %s: %s: the lines wait in memory (at most %zu bytes), those "
               "beyond are counted and lost; the loop goes on\n",
               path_.c_str(), std::strerror(err), max_buffered_);
}

void EventLog::recovered_locked() {
  const double failed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - failing_since_).count();
  std::fprintf(stderr,
               "<4>ambd: event log %s: written again after %.1f s; %llu lines lost meanwhile\n",
               path_.c_str(), failed_s, static_cast<unsigned long long>(lost_while_failing_));
  nlohmann::ordered_json f = nlohmann::ordered_json::object();
  f["lines_lost"] = lost_while_failing_;
  f["lines_lost_total"] = health_.lines_lost;
  f["write_errors"] = errors_while_failing_;
  f["error"] = std::strerror(health_.last_errno);
  f["failed_s"] = failed_s;
  health_.failing = false;  // published by the write below
  lost_while_failing_ = 0;
  errors_while_failing_ = 0;
  // On the loop clock's scale there is no time here: the line carries the wall clock only.
  buffer_ += line_text(0.0, WallClock::now(), "event_log_recovered", f);
  ++lines_;
  write_buffer_locked();
}

void EventLog::write_buffer_locked() {
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      buffer_.erase(0, done);  // what was written is written; the rest waits
      failed_locked(err);
      publish_health_locked();
      errno = err;
      throw_system_error("write", path_);
    }
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
  publish_health_locked();
}

void EventLog::flush_locked() {
  write_buffer_locked();
  if (health_.failing) recovered_locked();
}

void EventLog::flush() {
  const std::lock_guard lock(mutex_);
  flush_locked();
}

void EventLog::sync() {
  const std::lock_guard lock(mutex_);
  const auto started = std::chrono::steady_clock::now();
  flush_locked();
  if (::fsync(fd_) != 0) {
    const int err = errno;
    ++health_.write_errors;
    health_.last_errno = err;
    publish_health_locked();
    errno = err;
    throw_system_error("fsync", path_);
  }
  const double took_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (took_s > max_sync_s_) max_sync_s_ = took_s;
}

void EventLog::publish_health_locked() noexcept {
  lines_lost_.store(health_.lines_lost, std::memory_order_relaxed);
  write_errors_.store(health_.write_errors, std::memory_order_relaxed);
  buffered_bytes_.store(buffer_.size(), std::memory_order_relaxed);
  last_errno_.store(health_.last_errno, std::memory_order_relaxed);
  failing_.store(health_.failing, std::memory_order_relaxed);
}

EventLogHealth EventLog::health() const noexcept {
  EventLogHealth h;
  h.lines_lost = lines_lost_.load(std::memory_order_relaxed);
  h.write_errors = write_errors_.load(std::memory_order_relaxed);
  h.buffered_bytes = buffered_bytes_.load(std::memory_order_relaxed);
  h.last_errno = last_errno_.load(std::memory_order_relaxed);
  h.failing = failing_.load(std::memory_order_relaxed);
  return h;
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
