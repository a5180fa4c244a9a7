#pragma once
// PID + Herzog's generalized notch filter (generalized_notch.hpp) on every radial axis: the
// published method paper A's compound controller is compared with. The PID always sees the raw
// sensed displacement; the GNF adds its harmonic injection to the PID's command and adapts it
// from an error per order (GnfObjective):
//   current       e = i_measured                          Herzog's current-free form
//   force         e = k_i i + k_x x_bearing               the housing force paper A reports
//   displacement  e = x_sensed                            the rotor centred on the sensor axis
// with x the sensed displacement minus the calibrated runout (RunoutTable, the same slow-roll
// calibration as the compound controller's) and x_bearing mixed to the bearing planes with two
// planes (bearing_mix_own / _other, as the compound controller). The gain matrices T_h come
// from the sampled loop (generalized_notch_design.hpp), tabulated over speed at construction.
//
// Why the objective matters for the comparison: current-free leaves the synchronous force
// k_x x(1x) (the unbalance response; about 26 dB below PID only for paper A, the PID + RC
// limit), force-free removes it. At an order where the only excitation is sensor runout that is
// NOT calibrated (3x and 5x in paper A's scenarios), the force objective would drive the force
// to -k_x r_h; the current objective is force-free there (no current, no motion, no force).
//
// Commands (CompensationControl): enable starts the GNF from zero coefficients; disable drops
// the injection and the PID tracks the last command (Pid::track, bumpless at that sample). The
// calibration runs the PID on the runout estimator's blind signal, as the compound controller.
// set_notch_theta sets the GNF's phase offset on every T_h (0 is Herzog's design; see
// GeneralizedNotch::set_phase). Below min_speed_hz the GNF is held off and reset.
// Health signal: diverged() once a coefficient exceeds coefficient_limit_A (latched until the
// next enable); with fallback_on_divergence the controller drops to PID at that sample.
//
// Real-time: step() and every command are noexcept and do not allocate. Nothing non-finite
// leaves: the GNF and the PID reject non-finite input and the sum is clamped to the PID limit.
#include <cstddef>
#include <vector>

#include "control/controllers/compensation_control.hpp"
#include "control/controllers/controller.hpp"
#include "control/controllers/generalized_notch.hpp"
#include "control/controllers/harmonic_fade.hpp"
#include "control/controllers/pid.hpp"
#include "control/controllers/pid_controller.hpp"
#include "control/controllers/runout_calibration.hpp"
#include "control/controllers/runout_session.hpp"
#include "control/dsp/axes.hpp"

namespace ambd::control {

struct GeneralizedNotchControllerParams {
  std::size_t axes = 2;
  double dt_s = 1e-4;
  PidGains pid;  ///< every axis; its output_limit_A also limits the total command
  AxisArray bias_A{};
  GeneralizedNotchParams notch;          ///< orders and eps (axes and dt_s must match)
  std::vector<GnfObjective> objectives;  ///< one per order
  double k_x_N_m = 2.8e6;                ///< design stiffnesses for the force error
  double k_i_N_A = 416.0;
  double bearing_mix_own = 1.0;
  double bearing_mix_other = 0.0;
  std::vector<int> runout_orders{1};  ///< calibrated and subtracted (construction only)
  RunoutEstimatorParams calibration;
  double coefficient_limit_A = 2.0;  ///< health trip on any |c| (A of injected current)
  bool fallback_on_divergence = true;
  double min_speed_hz = 5.0;
  bool compensating_at_start = false;
};

class GeneralizedNotchController final : public Controller, public CompensationControl {
 public:
  /// table: T_h over speed for params.notch's orders (design_generalized_notch_table with the
  /// same objectives). Throws std::invalid_argument for unusable parameters.
  GeneralizedNotchController(const GeneralizedNotchControllerParams& params,
                             GeneralizedNotchTable table);

  [[nodiscard]] std::size_t axes() const noexcept override { return params_.axes; }
  /// Real-time safe: one period (see the header comment).
  void step(const Measurement& measurement, const AxisArray& position_ref_m,
            AxisArray& current_ref_A) noexcept override;
  /// Real-time safe: every state to zero, compensation as at start; the runout table is kept.
  void reset() noexcept override;

  bool enable_compensation() noexcept override;
  void disable_compensation() noexcept override;
  /// The injection of the last compensating period fades out beside the PID (the contract in
  /// compensation_control.hpp).
  void fade_compensation(double weight) noexcept override;
  bool start_runout_calibration() noexcept override;
  bool finish_runout_calibration() noexcept override;
  [[nodiscard]] double runout_calibration_change() const noexcept override {
    return runout_.last_change();
  }
  void abort_runout_calibration() noexcept override { runout_.reset(); }
  [[nodiscard]] const RunoutTable& runout_table() const noexcept override {
    return runout_.table();
  }
  bool load_runout_table(const RunoutTable& table) noexcept override;
  bool set_notch_theta(double theta_rad) noexcept override;
  [[nodiscard]] CompensationStatus compensation_status() const noexcept override;

  [[nodiscard]] bool diverged() const noexcept { return diverged_; }
  [[nodiscard]] bool compensating() const noexcept { return compensating_; }
  [[nodiscard]] const GeneralizedNotch& notch() const noexcept { return gnf_; }
  [[nodiscard]] const PidController& pid() const noexcept { return pid_; }
  [[nodiscard]] const GeneralizedNotchControllerParams& params() const noexcept { return params_; }
  [[nodiscard]] const AxisArray& last_command_A() const noexcept { return last_command_A_; }

 private:
  GeneralizedNotchControllerParams params_;
  PidController pid_;
  GeneralizedNotch gnf_;
  RunoutSession runout_;
  bool compensating_ = false;
  bool suspended_ = false;
  bool diverged_ = false;
  bool fell_back_ = false;
  AxisArray last_command_A_{};
  AxisArray injection_A_{};  // the GNF's output of the last compensating period
  HarmonicFade fade_;
};

}  // namespace ambd::control
