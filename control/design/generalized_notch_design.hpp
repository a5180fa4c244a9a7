#pragma once
// Herzog's choice of the generalized notch filter's gain matrices (generalized_notch.hpp):
// T_h = G_h^-1, G_h the response of the SAMPLED loop, with the PID closed, from the injection
// (added to every axis's current reference) to the error the order is adapted from, at
// z = e^{j h Omega Ts}. Analysis time only: allocates and throws.
//
// The loop, per sample (the simulator's timing): the controller reads the sensed displacement x_k
// and the measured current i_k, writes u_k = v_k - C(z) x_k (C the PID law from error to current,
// error = reference - x), and u reaches the amplifier delay_samples periods later, held by a
// zero-order hold. With P_x, P_i the ZOH plant from u to x and to i, delayed, the injection v
// gives u = (I + C P_x)^-1 v and
//     current       e = i               G = P_i (I + C P_x)^-1
//     force         e = k_i i + k_x M x G = (k_i P_i + k_x M P_x) (I + C P_x)^-1
//     displacement  e = x               G = P_x (I + C P_x)^-1
// M maps the sensed displacements to the bearing planes' (identity with one plane; with two,
// x_bearing = own x_a + other x_b for the axis of the same direction in the other plane). The
// force objective is the synchronous force on the housing that paper A's table reports
// (k_x x + k_i i with the design stiffnesses); Herzog's current-free form (e = i) leaves
// k_x x there.
//
// The measured currents are the plant's states named "i_<axis> [A]" for its inputs
// "i_ref_<axis> [A]" (the amplifier outputs: models A and C).
#include <complex>
#include <cstddef>
#include <functional>
#include <span>

#include <Eigen/Core>

#include "control/controllers/generalized_notch.hpp"
#include "control/design/loop_analysis.hpp"
#include "control/dsp/state_space.hpp"
#include "control/plant/linear_model.hpp"

namespace ambd::control {

struct GnfDesignSettings {
  double ts_s = 1e-4;
  int delay_samples = 1;  ///< computation delay u -> amplifier, whole periods
  double k_x_N_m = 0.0;   ///< design displacement stiffness (force objective)
  double k_i_N_A = 1.0;   ///< design current stiffness (force objective)
  double bearing_mix_own = 1.0;
  double bearing_mix_other = 0.0;
};

/// The sampled loop of all axes at one speed: the ZOH plant with displacement and current
/// outputs, the PID law of each axis.
class GnfLoopModel {
 public:
  /// controller: the per-axis law (a PidController). Throws std::invalid_argument if the plant
  /// has no current state for an input, or its axes differ from the controller's.
  GnfLoopModel(const plant::LinearModel& plant, const LinearisableController& controller,
               std::size_t axes, const GnfDesignSettings& settings);

  /// axes x axes: injection -> error of `objective` at omega (signed, rad/s).
  [[nodiscard]] Eigen::MatrixXcd injection_response(double omega_rad_s,
                                                    GnfObjective objective) const;

 private:
  StateSpace zoh_;  // outputs: displacements (axes), then currents (axes)
  const LinearisableController* controller_;
  std::size_t axes_;
  GnfDesignSettings settings_;
};

/// Speeds of the table: first_hz, first_hz + step_hz, ..., points of them.
struct GnfSpeedGrid {
  double first_hz = 5.0;
  double step_hz = 2.0;
  std::size_t points = 200;
};

/// T_h = G_h^-1 at every grid speed and order (objectives[o] for orders[o]). plant(speed_hz)
/// gives the linearisation at that speed. Throws std::domain_error where G_h is singular
/// (reciprocal condition number below 1e-12).
[[nodiscard]] GeneralizedNotchTable design_generalized_notch_table(
    const std::function<plant::LinearModel(double speed_hz)>& plant,
    const LinearisableController& controller, std::size_t axes, const GnfDesignSettings& settings,
    std::span<const int> orders, std::span<const GnfObjective> objectives,
    const GnfSpeedGrid& grid);

}  // namespace ambd::control
