#pragma once
// Counts landings on a touchdown bearing, so that one landing that chatters on the ring
// counts once and a rotor that really lifts off and comes back counts again.

namespace ambd::plant {

/// Rule: a contact counts when the radial excursion exceeds the clearance while the counter
/// is armed; counting disarms it. It re-arms only once the excursion has come back below
/// clearance - rearm_gap (the rotor has lifted clearly off the ring). Bounces and chatter
/// that stay within rearm_gap of the ring are part of the same contact. A rotor that starts
/// within the rearm band (e.g. resting on the ring) starts disarmed: resting is not a new
/// contact. Feed it after every integrator sub-step, so short contacts are not missed.
class ContactCounter {
 public:
  ContactCounter() = default;
  ContactCounter(double clearance_m, double rearm_gap_m, double initial_radius_m) noexcept
      : clearance_m_(clearance_m),
        rearm_below_m_(clearance_m - rearm_gap_m),
        armed_(initial_radius_m < rearm_below_m_) {}

  /// Real-time safe. Updates with the present radial excursion [m].
  void update(double radius_m) noexcept {
    if (armed_ && radius_m > clearance_m_) {
      ++count_;
      armed_ = false;
    } else if (!armed_ && radius_m < rearm_below_m_) {
      armed_ = true;
    }
  }

  [[nodiscard]] int count() const noexcept { return count_; }
  [[nodiscard]] bool armed() const noexcept { return armed_; }

 private:
  double clearance_m_ = 0.0;
  double rearm_below_m_ = 0.0;
  bool armed_ = false;
  int count_ = 0;
};

}  // namespace ambd::plant
