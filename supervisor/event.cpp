#include "supervisor/event.hpp"

#include <cstdio>

namespace ambd::supervisor {

std::string_view to_string(EventType type) noexcept {
  switch (type) {
    case EventType::kTransition:
      return "transition";
    case EventType::kAlarmRaised:
      return "alarm_raised";
    case EventType::kAlarmCleared:
      return "alarm_cleared";
    case EventType::kCommandAccepted:
      return "command_accepted";
    case EventType::kCommandRefused:
      return "command_refused";
  }
  return "invalid";
}

std::string to_string(const Event& e) {
  char head[64];
  std::snprintf(head, sizeof head, "t=%.6f s ", e.t_s);
  std::string s = head;
  s += to_string(e.type);
  s += ' ';
  if (e.type == EventType::kTransition) {
    s += to_string(e.from);
    s += " -> ";
    s += to_string(e.to);
    s += ": ";
  } else {
    s += "in ";
    s += to_string(e.from);
    s += ": ";
  }
  if (e.type == EventType::kCommandAccepted || e.type == EventType::kCommandRefused) {
    s += to_string(e.command);
    s += e.type == EventType::kCommandAccepted ? "" : " refused: ";
  }
  if (e.type != EventType::kCommandAccepted) s += to_string(e.reason);
  if (e.value != 0.0) {
    char value[48];
    std::snprintf(value, sizeof value, " (%.6g)", e.value);
    s += value;
  }
  return s;
}

}  // namespace ambd::supervisor
