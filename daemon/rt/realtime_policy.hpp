#pragma once
// Issue 5's rule for a loop that did not get real-time scheduling: the sim rig runs anyway
// (as SCHED_OTHER, and says so), but a real rig -- one whose Rig::requires_realtime() is true --
// does not lift the rotor unless the config explicitly allows it (`rt.allow_non_realtime`):
// late periods on hardware are missed current updates on a rotor in the air. The RT loop
// applies this to every levitate command before the supervisor sees it (RtLoop::period).

namespace ambd::daemon {

/// Real-time safe. True when a levitate command may go to the supervisor. rig_requires_realtime:
/// the rig's own answer (Rig::requires_realtime()).
[[nodiscard]] constexpr bool levitation_permitted(bool rig_requires_realtime, bool realtime,
                                                  bool allow_non_realtime) noexcept {
  return realtime || allow_non_realtime || !rig_requires_realtime;
}

}  // namespace ambd::daemon
