#include "daemon/records/trip_capture.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ambd::daemon {

TripCapture::TripCapture(double rate_hz, double before_s, double after_s)
    : before_s_(before_s), after_s_(after_s) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz) || !(before_s >= 0.0) || !(after_s >= 0.0)) {
    throw std::invalid_argument("trip capture: rate must be positive, spans non-negative");
  }
  const auto span = static_cast<std::size_t>(std::ceil((before_s + after_s) * rate_hz)) + 1;
  ring_.resize(span + kTelemetryCapacity);
}

void TripCapture::push(const TelemetryRecord& r) noexcept {
  ring_[next_] = r;
  next_ = next_ + 1 == ring_.size() ? 0 : next_ + 1;
  if (size_ < ring_.size()) ++size_;
}

double TripCapture::newest_t_s() const noexcept {
  if (size_ == 0) return 0.0;
  return ring_[next_ == 0 ? ring_.size() - 1 : next_ - 1].t_s;
}

std::vector<TelemetryRecord> TripCapture::window(double from_s, double to_s) const {
  std::vector<TelemetryRecord> out;
  const std::size_t n = ring_.size();
  const std::size_t oldest = (next_ + n - size_) % n;
  for (std::size_t k = 0; k < size_; ++k) {
    const TelemetryRecord& r = ring_[(oldest + k) % n];
    if (r.t_s >= from_s && r.t_s <= to_s) out.push_back(r);
  }
  return out;
}

std::string capture_csv_header(std::span<const std::string> axis_names) {
  std::string h = "t_s,seq";
  auto columns = [&](const char* prefix) {
    for (const std::string& a : axis_names) {
      h += ',';
      h += prefix;
      h += a;
    }
  };
  columns("");
  columns("i_ref_");
  columns("i_");
  h += ",speed_hz,angle_rad,once_per_rev,state,mode\n";
  return h;
}

std::string capture_csv(const std::vector<TelemetryRecord>& records,
                        std::span<const std::string> axis_names) {
  const std::size_t axes = axis_names.size();
  std::string s = capture_csv_header(axis_names);
  s.reserve(s.size() + records.size() * (40 + axes * 48));
  char buf[64];
  auto number = [&](const char* format, double v) {
    std::snprintf(buf, sizeof buf, format, v);
    s += ',';
    s += buf;
  };
  for (const TelemetryRecord& r : records) {
    std::snprintf(buf, sizeof buf, "%.7f,%llu", r.t_s, static_cast<unsigned long long>(r.seq));
    s += buf;
    for (std::size_t a = 0; a < axes; ++a) number("%.9g", r.measurement.displacement_m[a]);
    for (std::size_t a = 0; a < axes; ++a) number("%.9g", r.current_ref_A[a]);
    for (std::size_t a = 0; a < axes; ++a) number("%.9g", r.measurement.current_A[a]);
    number("%.9g", r.measurement.speed_hz);
    number("%.9g", r.measurement.angle_rad);
    s += r.measurement.once_per_rev ? ",1," : ",0,";
    s += supervisor::to_string(r.state);
    s += ',';
    s += supervisor::to_string(r.mode);
    s += '\n';
  }
  return s;
}

std::string capture_file_name(WallClock::time_point trip_time, supervisor::Reason reason) {
  return "trip-" + compact_utc(trip_time) + "-" + std::string(supervisor::to_string(reason)) +
         ".csv";
}

std::uint64_t missing_periods(const std::vector<TelemetryRecord>& records) {
  std::uint64_t missing = 0;
  for (std::size_t k = 1; k < records.size(); ++k) {
    if (records[k].seq > records[k - 1].seq + 1) missing += records[k].seq - records[k - 1].seq - 1;
  }
  return missing;
}

}  // namespace ambd::daemon
