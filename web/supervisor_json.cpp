#include "web/supervisor_json.hpp"

#include <numbers>

#include "supervisor/transition_table.hpp"

namespace ambd::web {

nlohmann::ordered_json supervisor_json(std::span<const supervisor::SchedulePoint> theta_schedule) {
  using supervisor::to_string;
  constexpr double kDeg = 180.0 / std::numbers::pi;
  nlohmann::ordered_json states = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < supervisor::kStateCount; ++i) {
    states.push_back(to_string(static_cast<supervisor::State>(i)));
  }
  nlohmann::ordered_json transitions = nlohmann::ordered_json::array();
  for (const supervisor::Transition& t : supervisor::kTransitions) {
    transitions.push_back({{"from", to_string(t.from)},
                           {"event", to_string(t.event)},
                           {"guard", to_string(t.guard)},
                           {"to", to_string(t.to)},
                           {"action", to_string(t.action)}});
  }
  nlohmann::ordered_json schedule = nlohmann::ordered_json::array();
  for (const supervisor::SchedulePoint& p : theta_schedule) {
    nlohmann::ordered_json point{{"speed_hz", p.speed_hz}, {"theta_deg", p.theta_rad * kDeg}};
    if (p.has_stable) {
      point["stable_deg"] = {p.stable_from_rad * kDeg, p.stable_to_rad * kDeg};
    }
    if (p.has_conical) point["conical_theta_deg"] = p.conical_theta_rad * kDeg;
    schedule.push_back(std::move(point));
  }
  return {{"states", std::move(states)},
          {"transitions", std::move(transitions)},
          {"theta_schedule", std::move(schedule)}};
}

}  // namespace ambd::web
