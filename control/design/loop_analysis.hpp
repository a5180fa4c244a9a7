#pragma once
// The sampled loop of one radial axis, as the controller really sees it: the plant held by a
// zero-order hold, the computation delay, and the discrete controller. Analysis time only.
#include <complex>
#include <cstddef>
#include <functional>

#include "control/controllers/linearisable_controller.hpp"
#include "control/design/frequency_response.hpp"
#include "control/dsp/state_space.hpp"
#include "control/plant/linear_model.hpp"

namespace ambd::control {

/// Response of a discrete controller from displacement error [m] to current reference [A]
/// at omega (its law evaluated at z = e^{j omega Ts}).
using ControllerResponse = std::function<std::complex<double>(double omega_rad_s)>;

/// One axis's loop broken at the controller output: L = C(z) z^-delay P_zoh(z), z = e^{j w Ts}.
/// The other axes' loops are open, so this is exact where the plant's axes are decoupled
/// (models A and B about the centre), not for model C's coupled bearing planes.
class SampledAxisLoop {
 public:
  SampledAxisLoop(const plant::LinearModel& plant, std::size_t axis, ControllerResponse controller,
                  double ts_s, int delay_samples);

  /// Loop gain at omega (negative feedback: S = 1 / (1 + L)).
  [[nodiscard]] std::complex<double> operator()(double omega_rad_s) const;
  /// The sampled plant alone, current reference -> sensed displacement, with the delay.
  [[nodiscard]] std::complex<double> plant_response(double omega_rad_s) const;

 private:
  StateSpace plant_zoh_;
  ControllerResponse controller_;
  double ts_s_;
  int delay_samples_;
};

/// Crossover, margins, peak sensitivity and its ISO 14839-3 zone of the sampled axis loop,
/// from 1 rad/s to the Nyquist frequency.
[[nodiscard]] LoopFigures sampled_loop_figures(const SampledAxisLoop& loop, double ts_s);

}  // namespace ambd::control
