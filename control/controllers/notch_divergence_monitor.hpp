#pragma once
// Health of an adaptive notch in its loop, for the supervisor's fallback decision: "is the
// notch diverging?" (paper A's notch diverges when |arg S1(j Omega) + theta| >= 90 deg; see
// adaptive_notch.hpp).
//
// What it watches: the notch's ROTOR-FRAME estimate w (AdaptiveNotch::rotor_frame_estimate()),
// averaged over fixed windows. The drift of that average, D_n = |m_n - m_{n-1}| / window_s,
// is the synchronous error the notch is still correcting (its update is kappa e per sample).
// In the first-order picture of the notch's slow mode, w(t) = w_inf + (w_0 - w_inf) e^{lambda t}
// with one complex lambda, so D is proportional to e^{Re(lambda) t}: it only ever FALLS while
// the notch converges (also during the build-up from zero, when the amplitude A itself rises
// fast) and only ever RISES, at a steady rate, while it diverges. A disturbance step (speed or
// unbalance change) makes D jump up once and then fall again.
//
// Trip rule (latched until reset()):
// - growth: D has grown by at least e^{trip_growth_rate_per_s * window_s} in each of the last
//   `growing_windows` windows, and D is above drift_floor_per_s (below it, D is noise);
// - amplitude: |w| > amplitude_limit (the backstop for divergence slower than the growth
//   threshold, whose D grows too slowly to count);
// - non-finite: w is not finite.
// Averaging over a window also removes most of what non-synchronous content (harmonics, the
// backward whirl of an elliptic orbit, noise) does to w: a tone at w_t makes w ripple at
// w_t - Omega with amplitude about eps B / |w_t - Omega|, reduced by the window average to at
// most about 4 eps B / (|w_t - Omega|^2 window_s^2) in D.
//
// Choosing the numbers: drift_floor_per_s well above the noise drift (about eps sigma_n /
// sqrt(window samples) for white sensor noise sigma_n, plus the ripple above) and well below the
// drift at which divergence matters (about eps |S1| times the synchronous amplitude of concern):
// a few percent of eps times that amplitude is a start. trip_growth_rate_per_s below the
// divergence rates to catch (the first-order rate is eps |S1| |cos(arg S1 + theta)|).
#include <complex>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string_view>

namespace ambd::control {

struct NotchDivergenceParams {
  double dt_s = 1e-4;                   ///< period of update() calls, > 0
  double window_s = 0.02;               ///< averaging window, >= dt_s (rounded to samples)
  std::size_t growing_windows = 5;      ///< consecutive growing windows to trip, 1..16
  double trip_growth_rate_per_s = 1.0;  ///< minimum growth rate of D to count, > 0
  double drift_floor_per_s = 0.0;       ///< D below this never trips [estimate unit / s], >= 0
  double amplitude_limit = std::numeric_limits<double>::infinity();  ///< |w| trip, > 0
};

/// Why the parameters cannot be used, or an empty view. Never allocates.
[[nodiscard]] std::string_view notch_divergence_problem(const NotchDivergenceParams& p) noexcept;

enum class NotchTrip : std::uint8_t {
  kNone,       ///< healthy (or not yet enough data)
  kGrowth,     ///< the drift grew steadily: divergence
  kAmplitude,  ///< the estimate exceeded amplitude_limit
  kNonFinite,  ///< the estimate was not finite
};

/// Watches one notch; call update() once per period with its rotor-frame estimate. Real-time
/// safe after construction; construction throws std::invalid_argument on bad parameters.
class NotchDivergenceMonitor {
 public:
  static constexpr std::size_t kMaxGrowingWindows = 16;

  explicit NotchDivergenceMonitor(const NotchDivergenceParams& params);

  /// Real-time safe: one period. Returns true while tripped (latched).
  bool update(std::complex<double> rotor_frame_estimate) noexcept;
  /// Real-time safe: clears the trip and all history (call after the notch is reset).
  void reset() noexcept;

  [[nodiscard]] bool tripped() const noexcept { return trip_ != NotchTrip::kNone; }
  [[nodiscard]] NotchTrip trip() const noexcept { return trip_; }
  /// The last completed window's drift D [estimate unit / s] (0 before two windows).
  [[nodiscard]] double drift_per_s() const noexcept { return drift_per_s_; }
  /// ln(D_n / D_{n-1}) / window_s of the last window [1/s] (0 before three windows).
  [[nodiscard]] double growth_rate_per_s() const noexcept { return growth_rate_per_s_; }
  /// How many of the last windows in a row grew at the trip rate (above the floor).
  [[nodiscard]] std::size_t growing_count() const noexcept { return growing_count_; }
  [[nodiscard]] std::size_t window_samples() const noexcept { return window_samples_; }
  [[nodiscard]] const NotchDivergenceParams& params() const noexcept { return params_; }

 private:
  void close_window() noexcept;

  NotchDivergenceParams params_;
  std::size_t window_samples_ = 1;
  double window_s_ = 0.0;  // window_samples_ * dt_s

  std::complex<double> sum_{0.0, 0.0};
  std::size_t in_window_ = 0;
  std::complex<double> last_mean_{0.0, 0.0};
  std::size_t windows_ = 0;  // completed windows, saturating at 3
  double drift_per_s_ = 0.0;
  double growth_rate_per_s_ = 0.0;
  std::size_t growing_count_ = 0;
  NotchTrip trip_ = NotchTrip::kNone;
};

}  // namespace ambd::control
