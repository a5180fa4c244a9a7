#pragma once
// Loop figures of a feedback loop from its loop gain L(j omega): crossover, phase margin,
// gain margins, peak sensitivity and its ISO 14839-3 zone. Analysis-time: allocates, may
// throw; never call it from the control loop.
#include <complex>
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "control/dsp/decibel.hpp"
#include "control/dsp/iso14839.hpp"

namespace ambd::control {

/// Loop gain L(j omega) of a negative-feedback loop, at omega [rad/s] > 0: the product of
/// everything around the loop (controller, amplifier, plant, sensor, delays, sampling), so
/// that the loop closes as S = 1 / (1 + L).
using LoopGain = std::function<std::complex<double>(double omega_rad_s)>;

/// Output sensitivity S = 1 / (1 + L).
[[nodiscard]] inline std::complex<double> sensitivity(std::complex<double> loop_gain) noexcept {
  return 1.0 / (1.0 + loop_gain);
}

/// Complementary sensitivity T = L / (1 + L) = 1 - S.
[[nodiscard]] inline std::complex<double> complementary_sensitivity(
    std::complex<double> loop_gain) noexcept {
  return loop_gain / (1.0 + loop_gain);
}

/// Gain margin at one -180 deg phase crossing (L real and negative): multiplying the loop
/// gain by `factor` puts L on -1 there.
struct GainMargin {
  double omega_rad_s = 0.0;
  double frequency_hz = 0.0;
  double factor = 0.0;  ///< 1 / |L| at the crossing
  double db = 0.0;      ///< db(factor): > 0 the gain may rise by this, < 0 it may fall by this
};

struct LoopFigures {
  /// Gain crossover: the highest frequency where |L| falls through 1 (NaN if |L| never does
  /// in the range; has_crossover tells).
  bool has_crossover = false;
  double crossover_rad_s = 0.0;
  double crossover_hz = 0.0;
  /// 180 deg + arg L at the crossover, wrapped to (-180, 180] deg.
  double phase_margin_deg = 0.0;

  /// Largest |S| over the range, its dB value and where it is.
  double peak_sensitivity = 0.0;
  double peak_sensitivity_db = 0.0;
  double peak_sensitivity_rad_s = 0.0;
  double peak_sensitivity_hz = 0.0;
  /// True if the peak is at an end of the range: the true peak may lie outside it.
  bool peak_at_range_end = false;
  /// ISO 14839-3 zone of peak_sensitivity_db.
  IsoZone sensitivity_zone = IsoZone::kD;

  /// Every -180 deg phase crossing in the range (any multiple: -180, -540, ...), by frequency.
  std::vector<GainMargin> phase_crossings;
  /// The crossing whose factor is the largest below 1: how far the gain may FALL before the
  /// loop goes unstable. Exists when |L| > 1 at a -180 deg crossing, as for an open-loop
  /// unstable plant (an AMB's negative stiffness) under PID control. Empty: no lower limit
  /// found in the range.
  std::optional<GainMargin> lower_gain_margin;
  /// The crossing whose factor is the smallest at or above 1: how far the gain may RISE.
  /// Empty: the phase never reaches -180 deg above the crossover in the range.
  std::optional<GainMargin> upper_gain_margin;
};

/// Loop figures of `loop_gain` on a logarithmic grid of `points` frequencies from
/// omega_min_rad_s to omega_max_rad_s (both included), refined off the grid:
/// - the gain crossover and each phase crossing are bracketed by the grid, then bisected in
///   log omega on L itself to machine precision;
/// - the peak of |S| is refined by golden-section search around each of the largest local
///   maxima on the grid, so it does not depend on the grid spacing as long as the grid
///   resolves the peak's hump (a resonance much narrower than one grid step can be missed:
///   4000 points over 4 decades step by 0.23 %).
/// The margins are those of the loop as it is; whether it is stable comes from its
/// closed-loop eigenvalues, not from here.
/// Throws std::invalid_argument unless 0 < omega_min_rad_s < omega_max_rad_s (finite) and
/// points >= 3, and std::domain_error if loop_gain returns a non-finite value on the grid.
[[nodiscard]] LoopFigures loop_figures(const LoopGain& loop_gain, double omega_min_rad_s,
                                       double omega_max_rad_s, std::size_t points = 4000);

/// `points` frequencies [rad/s] evenly spaced in log from omega_min_rad_s to omega_max_rad_s,
/// both ends exact (for Bode plots on the same grid loop_figures() uses). Same argument checks.
[[nodiscard]] std::vector<double> log_frequency_grid(double omega_min_rad_s, double omega_max_rad_s,
                                                     std::size_t points);

}  // namespace ambd::control
