#pragma once
// Test helper: paper A's PID and the compound controller of
// config/controllers/compound_paper_a.json as parameters (paper A's PID read as a discrete PID, the
// tuned RC, notch and staging), for the closed-loop tests on model A at 10 kHz.
#include <numbers>

#include "control/controllers/compound_controller.hpp"
#include "control/controllers/pid.hpp"

namespace ambd::test {

/// Paper A's PID (Table 1) read as a discrete PID, limited to 4 A, at 10 kHz.
inline control::PidGains paper_a_pid_gains() {
  control::PidGains g = control::from_discrete_paper_a({.kp = 1.5,
                                                        .ki = 0.001,
                                                        .kd = 35.0,
                                                        .alpha = 0.005,
                                                        .ts_s = 1e-4,
                                                        .input_cu_per_m = 4e4,
                                                        .output_A_per_cu = 0.5});
  g.output_limit_A = 4.0;
  return g;
}

inline control::CompoundControllerParams paper_a_compound_params() {
  control::CompoundControllerParams p;
  p.axes = 2;
  p.dt_s = 1e-4;
  p.pid = paper_a_pid_gains();
  p.rc.gain_A_per_A = 0.0101;
  p.rc.lead_samples = 4.5;
  p.rc.forgetting = 0.9995;
  p.rc.q_corner_rad_s = 4e4;
  p.rc.q_order = 2;
  p.notch.eps_rad_s = 100.0;
  p.notch.theta_rad = -55.0 * std::numbers::pi / 180.0;
  p.gcm_feedforward = true;
  p.amplifier_bandwidth_rad_s = 3640.0;
  p.monitor.drift_floor_per_s = 2e-6;
  p.monitor.amplitude_limit = 10e-6;
  p.rc_delay_s = 0.03;
  p.rc_ramp_s = 0.05;
  return p;
}

}  // namespace ambd::test
