#pragma once
// Off the RT thread: the loop's frequency responses at one excited frequency from the stepped
// sine's correlation sums (control/dsp/stepped_sine.hpp), with a coherence and a confidence
// bound from the spread of the integration blocks.
// Sensitivity test (the signal d at the controller's input, e = x + d, ISO 14839-3):
//   S = E/D, T = -X/D = 1 - S, L = -X/E, G = X/I.
// Plant test (d on the control current, i = u + d): G = X/I, S = I/D (the input sensitivity,
// equal to the output one for one axis), T = 1 - S, L = (1 - S)/S.
#include <complex>

#include "control/dsp/stepped_sine.hpp"

namespace ambd::control {

struct MeasuredResponse {
  double frequency_hz = 0.0;
  std::complex<double> sensitivity;    ///< S
  std::complex<double> complementary;  ///< T
  std::complex<double> open_loop;      ///< L
  std::complex<double> plant;          ///< G [m/A]: commanded current -> sensed displacement
  /// Block coherence of S's numerator against the excitation, |sum Y_b D_b*|^2 / (sum |Y_b|^2
  /// sum |D_b|^2): 1 when every block saw the same response, lower as noise spreads them.
  double sensitivity_coherence = 0.0;
  double plant_coherence = 0.0;  ///< the same for X against I
  /// Standard errors of the mean over the blocks: of 20 log10 |S| [dB] and arg S [deg], and
  /// of G's.
  double sensitivity_db_stderr = 0.0;
  double sensitivity_deg_stderr = 0.0;
  double plant_db_stderr = 0.0;
  double plant_deg_stderr = 0.0;
};

/// The estimates of one frequency. sensitivity_test: the signal was at the controller's input
/// (else on the current). A point with no excitation (D = 0) gives NaN responses.
[[nodiscard]] MeasuredResponse estimate_response(const SineCorrelation& c, bool sensitivity_test);

}  // namespace ambd::control
