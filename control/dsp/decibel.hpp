#pragma once
// The one decibel definition of ambd: every dB figure (loop margins, sensitivity peaks,
// harmonic levels, reports) goes through db(), so no two parts disagree on the reference.
#include <cmath>

namespace ambd::control {

/// Amplitude (root-power) decibels re 1 SI unit of the quantity: 20 log10(amplitude / 1).
/// A current of 1 A peak is 0 dB, 0.1 A is -20 dB; a gain factor 2 is +6.02 dB.
/// db(0) = -inf; a negative or NaN amplitude gives NaN. Allocation-free and noexcept.
[[nodiscard]] inline double db(double amplitude) noexcept {
  return 20.0 * std::log10(amplitude);
}

/// Inverse of db(): the amplitude (or gain factor) that is `decibels` re 1 SI unit.
[[nodiscard]] inline double from_db(double decibels) noexcept {
  return std::pow(10.0, decibels / 20.0);
}

}  // namespace ambd::control
