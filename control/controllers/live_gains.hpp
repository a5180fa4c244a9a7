#pragma once
// The gains an operator may change while the controller runs (daemon/config/live_params.hpp
// names them, validates them and hands them to the RT loop through a mailbox): the PID's, and a
// compound controller's harmonic ones. A controller that takes them implements LiveTunable; the
// RT loop reaches it with dynamic_cast, as it reaches CompensationControl.
//
// Bumpless: a new set is taken at a period boundary, between two step() calls. The PID keeps its
// state and, with integral action, moves the proportional part's change into its integral
// (Pid::set_gains_bumpless): a new kp does not step the command by (kp' - kp) e. The harmonic
// parts keep their memories and estimates (set_gain, set_eps, ...); the gains that scale an
// output (the compound controller's K_rc and eps1) ramp.
#include "control/controllers/pid.hpp"

namespace ambd::control {

struct LiveGains {
  PidGains pid;                  ///< every axis (discretisation and derivative source kept)
  double rc_gain_A_per_A = 0.0;  ///< compound: the repetitive controller's K_rc
  double rc_forgetting = 0.0;    ///< compound: the RC memory's a_f, [0, 1)
  double notch_eps_rad_s = 0.0;  ///< compound: the adaptive notch's convergence factor
  double gcm_eps1 = 0.0;         ///< compound: the stiffness compensation's eps1

  friend bool operator==(const LiveGains&, const LiveGains&) = default;
};

class LiveTunable {
 public:
  virtual ~LiveTunable() = default;
  /// The gains in use (the PID's of axis 0).
  [[nodiscard]] virtual LiveGains live_gains() const noexcept = 0;
  /// Real-time safe, at a period boundary: takes every gain the controller has (a plain PID
  /// only the pid ones), bumplessly (see the header comment). False, and nothing changed, if
  /// any is refused by its part's own check.
  virtual bool set_live_gains(const LiveGains& gains) noexcept = 0;
};

}  // namespace ambd::control
