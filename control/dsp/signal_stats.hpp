#pragma once
// Per-signal summary figures for reports: peak, rms, mean and extremes of a recorded window.
#include <span>

namespace ambd::control {

/// Largest absolute sample, max |x[n]|. NaN if the record is empty or holds a NaN
/// (so a corrupted trace cannot report a small peak). No allocation, noexcept.
[[nodiscard]] double peak_abs(std::span<const double> signal) noexcept;

/// Root mean square of the record as it is, sqrt(mean(x^2)), with the mean NOT removed:
/// a DC offset counts (a 1 V offset plus a 1 V-peak sine gives sqrt(1.5) V). Subtract the
/// mean first for the AC rms. NaN if the record is empty. No allocation, noexcept.
[[nodiscard]] double rms(std::span<const double> signal) noexcept;

/// Arithmetic mean. NaN if the record is empty. No allocation, noexcept.
[[nodiscard]] double mean(std::span<const double> signal) noexcept;

/// Smallest and largest sample (signed). Both NaN if the record is empty or holds a NaN.
/// No allocation, noexcept.
struct SignalRange {
  double min;
  double max;
};
[[nodiscard]] SignalRange range(std::span<const double> signal) noexcept;

}  // namespace ambd::control
