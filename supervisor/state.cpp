#include "supervisor/state.hpp"

namespace ambd::supervisor {

std::string_view to_string(State state) noexcept {
  switch (state) {
    case State::kIdle:
      return "idle";
    case State::kLevitating:
      return "levitating";
    case State::kLevitated:
      return "levitated";
    case State::kCompensating:
      return "compensating";
    case State::kFallback:
      return "fallback";
    case State::kLanding:
      return "landing";
    case State::kDegradedLanding:
      return "degraded_landing";
    case State::kFaulted:
      return "faulted";
  }
  return "invalid";
}

std::string_view to_string(ControllerMode mode) noexcept {
  switch (mode) {
    case ControllerMode::kOff:
      return "off";
    case ControllerMode::kPid:
      return "pid";
    case ControllerMode::kCompensating:
      return "compensating";
  }
  return "invalid";
}

}  // namespace ambd::supervisor
