#pragma once
// measure_sensitivity in a supervised scenario (docs/commissioning.md): the step becomes an
// excitation plan for the loop (daemon/rt/excitation.hpp), the loop's records are collected
// as they come, and the report sets the measured S, T, L, G per axis beside the model's:
// the same sampled loop `ambd analyze` computes, of the scenario's params file without its
// "overrides" (the design model; the overrides are the rig's departure from it).
#include <cstdint>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/config/timed_command.hpp"
#include "daemon/rt/excitation.hpp"
#include "daemon/sim/scenario.hpp"
#include "daemon/sim/simulator.hpp"

namespace ambd::sim {

/// The step's frequencies: log-spaced from from_hz to to_hz (both included),
/// points_per_decade of them per decade (rounded up to a whole number of steps).
[[nodiscard]] std::vector<double> sensitivity_frequencies_hz(const config::SensitivityRequest& q);

/// The loop's plan for the step (the frequencies must fit kMaxExcitationFrequencies).
[[nodiscard]] daemon::ExcitationPlan sensitivity_plan(const config::SensitivityRequest& q,
                                                      std::uint32_t id);

/// The excitation channels of a supervised run and the measurements made through them.
class SensitivityMeasurements {
 public:
  SensitivityMeasurements();
  [[nodiscard]] daemon::ExcitationPlanBox* plans() noexcept { return plans_.get(); }
  [[nodiscard]] daemon::ExcitationRing* records() noexcept { return records_.get(); }

  /// A measure_sensitivity step due now: its plan to the loop.
  void start(const config::TimedCommand& c, std::uint32_t id, double t_s, double speed_hz);
  /// The loop's records since the last call; their start, refusal and end as events.
  void drain(std::vector<Event>& events);
  /// The report's "measurements" (null when none was asked for).
  [[nodiscard]] nlohmann::json report(const Scenario& s) const;

 private:
  struct Run {
    config::SensitivityRequest request;
    std::uint32_t id = 0;
    double t_s = 0.0;
    double speed_hz = 0.0;
    std::string status = "queued";  // started, refused, finished, stopped
    std::string reason;
    double end_t_s = -1.0;
    std::vector<daemon::ExcitationRecord> points;
  };
  std::unique_ptr<daemon::ExcitationPlanBox> plans_;
  std::unique_ptr<daemon::ExcitationRing> records_;
  std::vector<Run> runs_;
};

}  // namespace ambd::sim
