#include "supervisor/theta_schedule.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ambd::supervisor {

std::string schedule_problem(std::span<const SchedulePoint> points) {
  if (points.empty()) return {};
  if (points.size() < 2) return "needs at least 2 points (or none)";
  if (points.size() > ThetaSchedule::kMaxPoints) {
    return "has " + std::to_string(points.size()) + " points, at most " +
           std::to_string(ThetaSchedule::kMaxPoints);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto where = "point " + std::to_string(i) + ": ";
    if (!std::isfinite(points[i].speed_hz) || !std::isfinite(points[i].theta_rad) ||
        !std::isfinite(points[i].conical_theta_rad)) {
      return where + "speed and theta must be finite";
    }
    if (points[i].has_conical != points[0].has_conical) {
      return where + "a conical theta on every point or on none";
    }
    if (i == 0) continue;
    if (!(points[i].speed_hz > points[i - 1].speed_hz)) {
      return where + "speeds must be strictly ascending";
    }
    if (!(std::abs(points[i].theta_rad - points[i - 1].theta_rad) < std::numbers::pi)) {
      return where + "theta jumps by pi or more from the point before (write the table unwrapped)";
    }
    if (!(std::abs(points[i].conical_theta_rad - points[i - 1].conical_theta_rad) <
          std::numbers::pi)) {
      return where +
             "conical theta jumps by pi or more from the point before (write the table "
             "unwrapped)";
    }
  }
  return {};
}

ThetaSchedule::ThetaSchedule(std::span<const SchedulePoint> points) {
  if (const std::string why = schedule_problem(points); !why.empty()) {
    throw std::invalid_argument("theta schedule: " + why);
  }
  size_ = points.size();
  for (std::size_t i = 0; i < size_; ++i) points_[i] = points[i];
}

std::optional<double> ThetaSchedule::theta_at(double speed_hz) const noexcept {
  return interpolate(speed_hz, &SchedulePoint::theta_rad);
}

std::optional<double> ThetaSchedule::conical_theta_at(double speed_hz) const noexcept {
  if (!has_conical()) return std::nullopt;
  return interpolate(speed_hz, &SchedulePoint::conical_theta_rad);
}

std::optional<double> ThetaSchedule::interpolate(double speed_hz,
                                                 double SchedulePoint::*phase) const noexcept {
  if (size_ == 0 || !(speed_hz >= points_[0].speed_hz) ||
      !(speed_hz <= points_[size_ - 1].speed_hz)) {
    return std::nullopt;  // NaN fails both comparisons and lands here
  }
  std::size_t i = 1;
  while (i < size_ - 1 && speed_hz > points_[i].speed_hz) ++i;
  const SchedulePoint& a = points_[i - 1];
  const SchedulePoint& b = points_[i];
  const double frac = (speed_hz - a.speed_hz) / (b.speed_hz - a.speed_hz);
  return a.*phase + frac * (b.*phase - a.*phase);
}

}  // namespace ambd::supervisor
