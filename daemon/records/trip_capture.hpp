#pragma once
// Post-trip capture: the last seconds of every signal at the full loop rate, kept by the
// non-RT side in a ring allocated once at start (fed from the RT loop's telemetry ring), and
// written on a trip to a CSV file beside the event log (docs/daemon.md, "Trip captures").
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "daemon/records/event_log.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "supervisor/reason.hpp"

namespace ambd::daemon {

class TripCapture {
 public:
  /// Room for before_s + after_s at rate_hz, plus one telemetry ring's worth: the drain may
  /// hand over that many records at once before the capture is cut. Throws
  /// std::invalid_argument on a non-positive rate or negative spans.
  TripCapture(double rate_hz, double before_s, double after_s);

  /// Keeps r, overwriting the oldest record when full. No allocation.
  void push(const TelemetryRecord& r) noexcept;

  /// The kept records with t_s in [from_s, to_s], oldest first.
  [[nodiscard]] std::vector<TelemetryRecord> window(double from_s, double to_s) const;

  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return ring_.size(); }
  /// t_s of the newest record (0 when empty).
  [[nodiscard]] double newest_t_s() const noexcept;
  [[nodiscard]] double before_s() const noexcept { return before_s_; }
  [[nodiscard]] double after_s() const noexcept { return after_s_; }

 private:
  std::vector<TelemetryRecord> ring_;
  std::size_t next_ = 0;  // slot of the next push
  std::size_t size_ = 0;
  double before_s_;
  double after_s_;
};

/// The CSV header, the signals named as in a simulation report (docs/scenario.md) by the
/// plant's axis names: t_s,seq,x,y,..,i_ref_x,..,i_x,..,speed_hz,angle_rad,once_per_rev,state,mode
[[nodiscard]] std::string capture_csv_header(std::span<const std::string> axis_names);
/// Header and one row per record.
[[nodiscard]] std::string capture_csv(const std::vector<TelemetryRecord>& records,
                                      std::span<const std::string> axis_names);
/// "trip-20261213T073000.123Z-zone_d.csv": the trip's wall-clock time and reason.
[[nodiscard]] std::string capture_file_name(WallClock::time_point trip_time,
                                            supervisor::Reason reason);
/// Periods missing from records (sequence-number gaps: telemetry dropped when full).
[[nodiscard]] std::uint64_t missing_periods(const std::vector<TelemetryRecord>& records);

}  // namespace ambd::daemon
