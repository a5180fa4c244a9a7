#include "control/controllers/notch_divergence_monitor.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ambd::control {

std::string_view notch_divergence_problem(const NotchDivergenceParams& p) noexcept {
  if (!std::isfinite(p.dt_s) || p.dt_s <= 0.0) return "dt_s must be finite and > 0";
  if (!std::isfinite(p.window_s) || p.window_s < p.dt_s) {
    return "window_s must be finite and >= dt_s";
  }
  if (p.window_s / p.dt_s > 1e9) return "window_s / dt_s must be <= 1e9";
  if (p.growing_windows < 1 || p.growing_windows > NotchDivergenceMonitor::kMaxGrowingWindows) {
    return "growing_windows must be in 1..16";
  }
  if (!std::isfinite(p.trip_growth_rate_per_s) || p.trip_growth_rate_per_s <= 0.0) {
    return "trip_growth_rate_per_s must be finite and > 0";
  }
  if (!std::isfinite(p.drift_floor_per_s) || p.drift_floor_per_s < 0.0) {
    return "drift_floor_per_s must be finite and >= 0";
  }
  if (std::isnan(p.amplitude_limit) || p.amplitude_limit <= 0.0) {
    return "amplitude_limit must be > 0 (infinity: none)";
  }
  return {};
}

NotchDivergenceMonitor::NotchDivergenceMonitor(const NotchDivergenceParams& params)
    : params_(params) {
  if (const std::string_view why = notch_divergence_problem(params); !why.empty()) {
    throw std::invalid_argument("NotchDivergenceMonitor: " + std::string(why));
  }
  window_samples_ = static_cast<std::size_t>(std::llround(params.window_s / params.dt_s));
  if (window_samples_ < 1) window_samples_ = 1;
  window_s_ = static_cast<double>(window_samples_) * params.dt_s;
}

bool NotchDivergenceMonitor::update(std::complex<double> w) noexcept {
  if (tripped()) return true;
  if (!std::isfinite(w.real()) || !std::isfinite(w.imag())) {
    trip_ = NotchTrip::kNonFinite;
    return true;
  }
  if (std::abs(w) > params_.amplitude_limit) {
    trip_ = NotchTrip::kAmplitude;
    return true;
  }
  sum_ += w;
  if (++in_window_ == window_samples_) close_window();
  return tripped();
}

void NotchDivergenceMonitor::close_window() noexcept {
  const std::complex<double> mean = sum_ / static_cast<double>(window_samples_);
  sum_ = {0.0, 0.0};
  in_window_ = 0;
  if (windows_ < 3) ++windows_;
  if (windows_ >= 2) {
    const double drift = std::abs(mean - last_mean_) / window_s_;
    if (windows_ >= 3) {
      // A drift that was exactly zero and is not now counts as growing at the trip rate.
      growth_rate_per_s_ = drift_per_s_ > 0.0
                               ? std::log(drift / drift_per_s_) / window_s_
                               : (drift > 0.0 ? params_.trip_growth_rate_per_s : 0.0);
      if (!std::isfinite(growth_rate_per_s_)) growth_rate_per_s_ = 0.0;
      const bool growing =
          drift > params_.drift_floor_per_s && growth_rate_per_s_ >= params_.trip_growth_rate_per_s;
      growing_count_ = growing ? growing_count_ + 1 : 0;
      if (growing_count_ >= params_.growing_windows) trip_ = NotchTrip::kGrowth;
    }
    drift_per_s_ = drift;
  }
  last_mean_ = mean;
}

void NotchDivergenceMonitor::reset() noexcept {
  sum_ = {0.0, 0.0};
  in_window_ = 0;
  last_mean_ = {0.0, 0.0};
  windows_ = 0;
  drift_per_s_ = 0.0;
  growth_rate_per_s_ = 0.0;
  growing_count_ = 0;
  trip_ = NotchTrip::kNone;
}

}  // namespace ambd::control
