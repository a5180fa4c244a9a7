#pragma once
// What every built-in plant shares around its own dynamics: the rotor's angle as the drive
// turns it, the simulated clock, and the latch that freezes the state once it has gone
// non-finite, tied together by one step(). A plant derives from it and writes only
// advance_state(), its equations over one step.
#include <cmath>

#include "control/plant/plant.hpp"
#include "control/plant/rotor_kinematics.hpp"

namespace ambd::plant {

class RotorPlant : public Plant {
 public:
  void set_speed_hz(double speed_hz) noexcept final { kinematics_.set_speed_hz(speed_hz); }
  /// Real-time safe. Once the state has gone non-finite it stays at the last finite state
  /// (finite() is false) while time and angle go on.
  void step(double dt_s, const AxisArray& current_ref_A) noexcept final {
    if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
    if (finite_) advance_state(dt_s, current_ref_A);
    // Time and angle go on after a divergence, so a run to a fixed end time still ends.
    kinematics_.advance(dt_s);
    time_s_ += dt_s;
  }
  [[nodiscard]] bool finite() const noexcept final { return finite_; }
  [[nodiscard]] double time_s() const noexcept final { return time_s_; }

 protected:
  /// Real-time safe: the plant's equations over dt_s from a finite state, the angle and speed
  /// as kinematics_ has them at the start; clears finite_ if the state leaves the finite.
  virtual void advance_state(double dt_s, const AxisArray& current_ref_A) noexcept = 0;

  /// Real-time safe: integrate() advances state (the plant's RK4 step); if state did not stay
  /// finite, the last finite one is kept, so nothing non-finite leaves, and the run is flagged
  /// diverged (finite() false).
  template <class State, class Integrate>
  void integrate_keeping_finite(State& state, Integrate&& integrate) noexcept {
    const State before = state;
    integrate();
    if (!state.allFinite()) {
      state = before;
      finite_ = false;
    }
  }

  RotorKinematics kinematics_;
  double time_s_ = 0.0;
  bool finite_ = true;
};

}  // namespace ambd::plant
