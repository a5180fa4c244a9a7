#pragma once
// The commands a harmonic-compensating controller (CompoundController,
// GeneralizedNotchController) takes besides its control step: switch the compensation on and
// off and fade its output, calibrate the sensor runout or load a stored table, set the notch
// phases, report its status. The RT loop (daemon/rt/rt_loop.cpp, applying the supervisor's
// decisions) and the plain simulator (scenario commands) reach it with dynamic_cast from a
// control::Controller, as design code reaches LinearisableController; the supervisor never
// calls it (it decides, the loop applies).
//
// Every method is real-time safe: called at a period boundary, between two step() calls.
#include <cstdint>

#include "control/controllers/runout_calibration.hpp"

namespace ambd::control {

/// What the controller is doing, for events and the supervisor.
struct CompensationStatus {
  bool compensating = false;  ///< the configured compensation parts are on (PID always is)
  bool suspended = false;     ///< on, but held off because the speed is below its minimum
  bool calibrating = false;   ///< a runout calibration is running (PID only, blind at its orders)
  bool runout_valid = false;  ///< a runout table is available (calibrated or loaded)
  bool diverged = false;      ///< the notch-divergence monitor tripped (latched)
  bool fell_back = false;     ///< compensation was dropped to PID because of that trip

  friend bool operator==(const CompensationStatus&, const CompensationStatus&) = default;
};

class CompensationControl {
 public:
  virtual ~CompensationControl() = default;

  /// Switches the configured compensation parts on from the present (PID) state. Bumpless: the
  /// parts start from zero. Clears a latched divergence. False (nothing changed) while a runout
  /// calibration or (compound) a stiffness identification runs.
  virtual bool enable_compensation() noexcept = 0;
  /// Drops to PID only, bumplessly: the PID continues from the last command (Pid::track).
  virtual void disable_compensation() noexcept = 0;
  /// The supervisor's fade (supervisor.hpp, Decision::compensation_weight), every period
  /// compensation is off, before step(). At the first call after compensation ended (by
  /// disable_compensation or the controller's own fallback) the harmonic parts' output of the
  /// last compensating period is taken back from the PID (which disable_compensation had
  /// made continue from the whole last command) and held; from then on step() adds it scaled
  /// by weight (clamped to [0, 1]) until a call with 0. Never called: the PID keeps the whole
  /// last command (the plain bumpless hand-over).
  virtual void fade_compensation(double weight) noexcept = 0;

  /// Starts a slow-roll runout calibration (drops compensation first). False (nothing
  /// changed) if the controller has no runout orders configured or (compound) a stiffness
  /// identification runs.
  virtual bool start_runout_calibration() noexcept = 0;
  /// Ends it: the settled estimate becomes the runout table. False if none was running, or if
  /// the estimate had not settled (runout_calibration_change() above the estimator's
  /// settle_tolerance: the table in use stays; calibrate longer).
  virtual bool finish_runout_calibration() noexcept = 0;
  /// How far the last finished calibration's estimate still moved in its last revolution, as a
  /// fraction of its largest amplitude (RunoutEstimator::revolution_change()).
  [[nodiscard]] virtual double runout_calibration_change() const noexcept = 0;
  /// Drops a running calibration (the rotor left the slow roll it needs): the table in use
  /// stays as it was.
  virtual void abort_runout_calibration() noexcept = 0;
  /// Installs a stored table (a per-rotor file, config runout.table) with the same axes and
  /// orders as the controller's; false (nothing changed) otherwise.
  virtual bool load_runout_table(const RunoutTable& table) noexcept = 0;
  /// The runout table in use (valid() false before a calibration or a load).
  [[nodiscard]] virtual const RunoutTable& runout_table() const noexcept = 0;

  /// New notch phase on every bearing plane (a modal notch: its translational mode), the
  /// notch's convention (adaptive_notch.hpp). Bumpless. False (nothing changed) if not finite.
  virtual bool set_notch_theta(double theta_rad) noexcept = 0;
  /// Whether the notch runs on the rotor's modes with a conical phase of its own (a modal
  /// notch, compound_controller.hpp); set_notch_theta then sets the translational phase.
  [[nodiscard]] virtual bool has_conical_notch() const noexcept { return false; }
  /// New conical notch phase. Bumpless. False (nothing changed) without a modal notch or if
  /// not finite.
  virtual bool set_conical_notch_theta(double /*theta_rad*/) noexcept { return false; }

  [[nodiscard]] virtual CompensationStatus compensation_status() const noexcept = 0;
};

}  // namespace ambd::control
