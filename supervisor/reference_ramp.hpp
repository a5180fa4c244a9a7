#pragma once
// A linear ramp of the position reference between two points, per axis: the levitation
// (touchdown position -> centre) and the landing (present reference -> touchdown position),
// for the supervisor and for the plain simulator's levitate/land commands.
#include <algorithm>
#include <cstddef>

#include "control/dsp/axes.hpp"
#include "supervisor/clock.hpp"

namespace ambd::supervisor {

class ReferenceRamp {
 public:
  void start(const control::AxisArray& from_m, const control::AxisArray& to_m, double t0_s,
             double duration_s) noexcept {
    from_m_ = from_m;
    to_m_ = to_m;
    t0_s_ = t0_s;
    duration_s_ = duration_s;
  }

  /// One axis held at value_m at both ends (a static reference on it, ramp or not), until the
  /// next start().
  void hold_axis(std::size_t axis, double value_m) noexcept {
    from_m_[axis] = value_m;
    to_m_[axis] = value_m;
  }

  /// Real-time safe: the reference at now_s (from before t0, to after t0 + duration).
  [[nodiscard]] control::AxisArray at(double now_s) const noexcept {
    const double frac = progress(now_s);
    control::AxisArray r{};
    for (std::size_t a = 0; a < r.size(); ++a) r[a] = from_m_[a] + (to_m_[a] - from_m_[a]) * frac;
    return r;
  }
  /// 0 at t0, 1 at and after t0 + duration.
  [[nodiscard]] double progress(double now_s) const noexcept {
    if (!(duration_s_ > 0.0) || done(now_s)) return 1.0;
    return std::clamp((now_s - t0_s_) / duration_s_, 0.0, 1.0);
  }
  [[nodiscard]] bool done(double now_s) const noexcept {
    return reached(now_s, t0_s_ + duration_s_);
  }
  [[nodiscard]] double end_s() const noexcept { return t0_s_ + duration_s_; }
  [[nodiscard]] const control::AxisArray& from_m() const noexcept { return from_m_; }
  [[nodiscard]] const control::AxisArray& to_m() const noexcept { return to_m_; }

 private:
  control::AxisArray from_m_{};
  control::AxisArray to_m_{};
  double t0_s_ = 0.0;
  double duration_s_ = 0.0;
};

}  // namespace ambd::supervisor
