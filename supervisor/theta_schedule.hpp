#pragma once
// The notch phase theta as a function of the measured speed: a table interpolated linearly,
// never extrapolated (outside the table the compensation is switched off). theta must follow
// the speed because arg S1(j Omega) does (control/controllers/adaptive_notch.hpp: stable for
// |arg S1 + theta| < 90 deg). A schedule for a modal notch (two bearing planes, one notch per
// rotor mode) carries the conical mode's phase beside it, interpolated the same way.
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>

#include "supervisor/config.hpp"

namespace ambd::supervisor {

/// Why the points cannot be a schedule, or an empty string: 0 points (no schedule) or 2 to
/// kMaxPoints, finite, speeds strictly ascending, neighbouring thetas less than pi apart (the
/// table is read unwrapped: interpolating across a 2 pi jump would sweep the whole circle);
/// the conical phase on every point or on none, under the same rules.
[[nodiscard]] std::string schedule_problem(std::span<const SchedulePoint> points);

class ThetaSchedule {
 public:
  static constexpr std::size_t kMaxPoints = 64;

  /// Throws std::invalid_argument with schedule_problem().
  explicit ThetaSchedule(std::span<const SchedulePoint> points);

  /// Real-time safe: theta [rad] at speed_hz, or nothing outside [first, last] speed (and for a
  /// non-finite speed or an empty schedule).
  [[nodiscard]] std::optional<double> theta_at(double speed_hz) const noexcept;
  /// Real-time safe: the conical phase [rad] at speed_hz, or nothing where theta_at() has
  /// nothing and for a schedule without conical phases.
  [[nodiscard]] std::optional<double> conical_theta_at(double speed_hz) const noexcept;
  [[nodiscard]] bool has_conical() const noexcept { return size_ > 0 && points_[0].has_conical; }
  [[nodiscard]] bool covers(double speed_hz) const noexcept {
    return theta_at(speed_hz).has_value();
  }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  /// The speeds it covers, [first, last] [Hz] (0, 0 when empty).
  [[nodiscard]] double first_speed_hz() const noexcept { return size_ ? points_[0].speed_hz : 0.0; }
  [[nodiscard]] double last_speed_hz() const noexcept {
    return size_ ? points_[size_ - 1].speed_hz : 0.0;
  }

 private:
  [[nodiscard]] std::optional<double> interpolate(double speed_hz,
                                                  double SchedulePoint::*phase) const noexcept;

  std::array<SchedulePoint, kMaxPoints> points_{};
  std::size_t size_ = 0;
};

}  // namespace ambd::supervisor
