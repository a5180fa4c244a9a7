#pragma once
// The command of a controller that can identify its bearings' stiffness on line
// (stiffness_identification.hpp) and adopt it for its stiffness compensation. The scenario
// runner (and later the supervisor) reaches it with dynamic_cast from a control::Controller,
// like CompensationControl.
//
// Every method is real-time safe: called at a period boundary, between two step() calls.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "control/controllers/stiffness_identification.hpp"
#include "control/dsp/axes.hpp"

namespace ambd::control {

/// The last identification's outcome.
struct StiffnessIdentificationStatus {
  bool running = false;
  std::uint64_t completed = 0;  ///< identifications finished so far (a new one: an event)
  std::size_t axes = 0;
  std::array<StiffnessEstimate, kMaxAxes> estimates{};
  /// Per axis: the estimate replaced the stiffness compensation's values.
  std::array<bool, kMaxAxes> adopted{};
  std::array<double, kMaxTestFrequencies> frequencies_hz{};  ///< those used (window bins)
  std::size_t frequency_count = 0;
};

/// What to do with an identification's result.
struct StiffnessIdentificationRequest {
  StiffnessTestSignal signal;
  /// Adopt each axis's valid estimate for the stiffness compensation (otherwise only report).
  bool adopt = true;
  /// An estimate further than this (relative) from the design k_x or k_i is not adopted: it
  /// is more likely a failed measurement than a bearing that far off its design.
  double max_deviation = 0.5;
};

class StiffnessIdentificationControl {
 public:
  virtual ~StiffnessIdentificationControl() = default;

  /// Why this controller cannot run the request (empty: it can). For load-time checks.
  [[nodiscard]] virtual std::string_view stiffness_identification_problem(
      const StiffnessIdentificationRequest& request) const noexcept = 0;
  /// Starts an identification under the PID (compensation is dropped first, bumplessly). False
  /// (nothing changed) if the request has a problem or a runout calibration runs.
  virtual bool start_stiffness_identification(
      const StiffnessIdentificationRequest& request) noexcept = 0;
  [[nodiscard]] virtual const StiffnessIdentificationStatus& stiffness_identification_status()
      const noexcept = 0;
};

}  // namespace ambd::control
