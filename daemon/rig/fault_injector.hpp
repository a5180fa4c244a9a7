#pragma once
// Applies a list of FaultSpecs to what a rig reads and writes (FaultRig calls it around any
// rig; a supervised simulation asks it for the loop faults). Everything is allocated at
// construction: begin_period(), corrupt() and the queries are real-time safe.
//
// Order per period: begin_period(t) (which faults are active; stuck values are captured at
// the first active period from the healthy reading), corrupt(sample) on the way in,
// corrupt(command) on the way out. Several faults on one channel apply in list order.
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "control/dsp/axes.hpp"
#include "control/plant/normal_generator.hpp"
#include "daemon/rig/fault_spec.hpp"

namespace ambd::daemon {

class FaultInjector {
 public:
  /// Throws std::invalid_argument with fault_problem() for a fault that cannot be injected,
  /// or for more than kMaxFaults.
  FaultInjector(const std::vector<FaultSpec>& faults, std::size_t axes, std::uint64_t seed);

  /// Real-time safe: the faults active at loop time t_s.
  void begin_period(double t_s) noexcept;
  /// Real-time safe: the sensor and speed faults, applied to a sample.
  void corrupt(control::Measurement& m) noexcept;
  /// Real-time safe: the amplifier faults, applied to the current references the coils get.
  void corrupt_command(control::AxisArray& current_ref_A) noexcept;

  /// The unbalance added by the active unbalance steps (eccentricity [m] and phase, summed as
  /// phasors); changed() tells the rig to apply it.
  struct UnbalanceAdded {
    double eccentricity_m = 0.0;
    double phase_rad = 0.0;
    bool changed = false;  ///< differs from the last period's
  };
  [[nodiscard]] UnbalanceAdded unbalance() const noexcept { return unbalance_; }
  /// The extra work time of the active overrun faults this period [s].
  [[nodiscard]] double loop_extra_s() const noexcept { return loop_extra_s_; }
  /// True while a stall is active: no period runs.
  [[nodiscard]] bool loop_stalled() const noexcept { return stalled_; }

  [[nodiscard]] std::size_t axes() const noexcept { return axes_; }
  [[nodiscard]] std::size_t size() const noexcept { return faults_.size(); }
  [[nodiscard]] const FaultSpec& spec(std::size_t i) const noexcept { return faults_[i].spec; }
  /// Whether fault i is active this period, and whether it became active or ended just now.
  [[nodiscard]] bool active(std::size_t i) const noexcept { return faults_[i].active; }
  [[nodiscard]] bool started(std::size_t i) const noexcept {
    return faults_[i].active && !faults_[i].was_active;
  }
  [[nodiscard]] bool ended(std::size_t i) const noexcept {
    return !faults_[i].active && faults_[i].was_active;
  }

 private:
  struct Slot {
    FaultSpec spec;
    bool active = false;
    bool was_active = false;
    bool captured = false;  // stuck: value holds the reading at the start
    double stuck = 0.0;
    double t_s = 0.0;             // this period's clock, for intermittent
    std::vector<double> history;  // delayed: the last delay_samples healthy readings
    std::size_t next = 0;
  };
  static double* channel(control::Measurement& m, const FaultSpec& f) noexcept;
  [[nodiscard]] static bool out_phase(const Slot& s) noexcept;
  double garbage(const FaultSpec& f) noexcept;

  std::vector<Slot> faults_;
  std::size_t axes_;
  plant::NormalGenerator normal_;
  std::mt19937_64 uniform_;
  UnbalanceAdded unbalance_{};
  double loop_extra_s_ = 0.0;
  bool stalled_ = false;
};

}  // namespace ambd::daemon
