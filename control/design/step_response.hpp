#pragma once
// Step-response figures of a recorded signal (overshoot, rise and settling time), for reports.
#include <span>

namespace ambd::control {

/// Figures of a record that starts at the step. NaN where a figure does not exist (the signal
/// never moved, never reached 90 %, or is still outside the band at the end).
struct StepResponseFigures {
  double initial = 0.0;  ///< first sample: the value before the step acted
  double final = 0.0;    ///< mean of the last tenth of the record: where it settled
  double peak = 0.0;     ///< farthest sample in the direction of the step
  /// (peak - final) / (final - initial), >= 0: overshoot beyond the settled value.
  double overshoot = 0.0;
  double rise_time_s = 0.0;      ///< from 10 % to 90 % of final - initial
  double settling_time_s = 0.0;  ///< from the first sample until it stays within the band
  /// (final - target) / (target - initial): what the loop leaves of the commanded step.
  double steady_state_error = 0.0;
};

/// The record x sampled every ts_s from the step instant; target is the commanded value and
/// band the settling band as a fraction of |final - initial| (e.g. 0.02) around final.
/// No allocation, noexcept.
[[nodiscard]] StepResponseFigures step_response_figures(std::span<const double> x, double ts_s,
                                                        double target, double band) noexcept;

}  // namespace ambd::control
