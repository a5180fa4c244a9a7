#pragma once
// A plant whose unbalance can change while it runs: a blade loss, or a balancing mass thrown
// off. The fault injector (daemon/rig/fault_injector.hpp) reaches it with dynamic_cast from a
// plant::Plant, as analysis code reaches Linearisable.
namespace ambd::plant {

class UnbalanceStep {
 public:
  virtual ~UnbalanceStep() = default;
  /// Real-time safe: an unbalance added to the configured one from the next step on, as a
  /// further eccentricity of the rotor's centre of mass [m] at phase_rad from the once-per-rev
  /// mark; (0, any) removes it. False (nothing changed) if not finite or negative.
  virtual bool set_added_unbalance(double eccentricity_m, double phase_rad) noexcept = 0;
};

}  // namespace ambd::plant
