#pragma once
// The frequency-domain view of a linear control law, so that design code (loop figures, the
// generalized notch's T_h) can evaluate the law the RT thread runs without the controller
// depending on the design code.
#include <complex>
#include <cstddef>

namespace ambd::control {

/// A controller whose per-axis law can be evaluated in frequency (PID and other linear laws).
/// Analysis code reaches it with dynamic_cast, as plant::Linearisable.
class LinearisableController {
 public:
  virtual ~LinearisableController() = default;
  /// error -> current reference of one axis at omega, the discrete law as implemented.
  [[nodiscard]] virtual std::complex<double> axis_response(std::size_t axis,
                                                           double omega_rad_s) const = 0;
};

}  // namespace ambd::control
