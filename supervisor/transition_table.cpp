#include "supervisor/transition_table.hpp"

namespace ambd::supervisor {

std::string_view to_string(Guard guard) noexcept {
  switch (guard) {
    case Guard::kAlways:
      return "always";
    case Guard::kSensorsPlausible:
      return "sensors_plausible";
    case Guard::kCompensationAllowed:
      return "compensation_allowed";
    case Guard::kSpeedInLimits:
      return "speed_in_limits";
    case Guard::kRetryAllowed:
      return "retry_allowed";
    case Guard::kLandingAfterTrip:
      return "landing_after_trip";
    case Guard::kLandingByOperator:
      return "landing_by_operator";
  }
  return "invalid";
}

std::string_view describe(Guard guard) noexcept {
  switch (guard) {
    case Guard::kAlways:
      return "-";
    case Guard::kSensorsPlausible:
      return "sample good (not stale, finite); every plane within touchdown_max_fraction of the "
             "clearance";
    case Guard::kCompensationAllowed:
      return "parts valid (at least one; stiffness needs notch); speed valid and inside the "
             "theta schedule";
    case Guard::kSpeedInLimits:
      return "requested speed finite, in [0, speed.max_hz]";
    case Guard::kRetryAllowed:
      return "retry.policy speed_band; retries used < retry.max_retries; retry.delay_s in "
             "fallback; speed inside the theta schedule";
    case Guard::kLandingAfterTrip:
      return "the landing was a trip";
    case Guard::kLandingByOperator:
      return "the landing was commanded";
  }
  return "invalid";
}

std::string_view to_string(Action action) noexcept {
  switch (action) {
    case Action::kStartLevitation:
      return "start_levitation";
    case Action::kFinishLevitation:
      return "finish_levitation";
    case Action::kStartLanding:
      return "start_landing";
    case Action::kTripLanding:
      return "trip_landing";
    case Action::kTripCoilsOff:
      return "trip_coils_off";
    case Action::kTripAxesOff:
      return "trip_axes_off";
    case Action::kCoilsOff:
      return "coils_off";
    case Action::kEnableCompensation:
      return "enable_compensation";
    case Action::kRetryCompensation:
      return "retry_compensation";
    case Action::kEnterFallback:
      return "enter_fallback";
    case Action::kCompensationOff:
      return "compensation_off";
    case Action::kSetSpeed:
      return "set_speed";
    case Action::kClearTrip:
      return "clear_trip";
  }
  return "invalid";
}

std::string transition_table_markdown() {
  std::string s =
      "| # | from | event | guard | to | action |\n"
      "|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < kTransitions.size(); ++i) {
    const Transition& t = kTransitions[i];
    s += "| " + std::to_string(i + 1) + " | `" + std::string(to_string(t.from)) + "` | `" +
         std::string(to_string(t.event)) + "` | " + std::string(describe(t.guard)) + " | `" +
         std::string(to_string(t.to)) + "` | " + std::string(to_string(t.action)) + " |\n";
  }
  return s;
}

}  // namespace ambd::supervisor
