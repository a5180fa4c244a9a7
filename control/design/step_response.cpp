#include "control/design/step_response.hpp"

#include <cmath>
#include <cstddef>
#include <limits>

namespace ambd::control {

StepResponseFigures step_response_figures(std::span<const double> x, double ts_s, double target,
                                          double band) noexcept {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  StepResponseFigures f{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  const std::size_t n = x.size();
  if (n < 2) return f;
  f.initial = x.front();
  const std::size_t tail = n / 10 > 0 ? n / 10 : 1;
  double sum = 0.0;
  for (std::size_t i = n - tail; i < n; ++i) sum += x[i];
  f.final = sum / static_cast<double>(tail);
  if (target != f.initial) f.steady_state_error = (f.final - target) / (target - f.initial);
  const double span = f.final - f.initial;
  if (!(std::abs(span) > 0.0) || !std::isfinite(span)) return f;
  const double direction = span > 0.0 ? 1.0 : -1.0;
  const double size = std::abs(span);

  double farthest = 0.0;
  std::size_t i10 = n;
  std::size_t i90 = n;
  std::size_t last_outside = n;  // n: never outside
  for (std::size_t i = 0; i < n; ++i) {
    const double moved = (x[i] - f.initial) * direction;
    if (std::isnan(moved)) return f;
    farthest = std::fmax(farthest, moved);
    if (i10 == n && moved >= 0.1 * size) i10 = i;
    if (i90 == n && moved >= 0.9 * size) i90 = i;
    if (std::abs(x[i] - f.final) > band * size) last_outside = i;
  }
  f.peak = f.initial + direction * farthest;
  f.overshoot = std::fmax(0.0, (farthest - size) / size);
  if (i10 < n && i90 < n) f.rise_time_s = static_cast<double>(i90 - i10) * ts_s;
  if (last_outside == n) {
    f.settling_time_s = 0.0;
  } else if (last_outside + 1 < n) {
    f.settling_time_s = static_cast<double>(last_outside + 1) * ts_s;
  }
  return f;
}

}  // namespace ambd::control
