#pragma once
// The report windows of a scenario run: every signal recorded over each window's periods, then
// statistics and harmonics per window (docs/scenario.md, "windows"). Shared by the plain and
// the supervised simulator.
#include <span>
#include <string>
#include <vector>

#include "daemon/sim/scenario.hpp"
#include "daemon/sim/simulator.hpp"

namespace ambd::sim {

class WindowRecorders {
 public:
  /// Allocates every window's sample buffers for a run of steps periods.
  WindowRecorders(const Scenario& scenario, long steps, std::size_t signal_count);

  /// True if period k falls in any window (the caller can skip building the row).
  [[nodiscard]] bool wanted(long k) const noexcept;
  /// The row of period k (one value per signal) and the rotor speed then.
  void record(long k, std::span<const double> row, double speed_hz);

  /// The windows' results, signals named by names.
  [[nodiscard]] std::vector<WindowResult> results(const Scenario& scenario,
                                                  const std::vector<std::string>& names) const;

 private:
  struct Recorder {
    long first_k = 0;
    long last_k = 0;                           // inclusive
    std::vector<std::vector<double>> samples;  // per signal
    double speed_sum_hz = 0.0;
  };
  std::vector<Recorder> recorders_;
};

}  // namespace ambd::sim
