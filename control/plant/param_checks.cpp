#include "control/plant/param_checks.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "control/plant/stage_phasors.hpp"

namespace ambd::plant {

void require_positive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(what) + " must be positive and finite");
  }
}

void require_finite(double v, const char* what) {
  if (!std::isfinite(v)) throw std::invalid_argument(std::string(what) + " must be finite");
}

void require_amplifier(const AmplifierParams& amplifier) {
  require_positive(amplifier.time_constant_s, "amplifier.time_constant_s");
  require_positive(amplifier.current_limit_A, "amplifier.current_limit_A");
}

void require_touchdown(const TouchdownParams& touchdown) {
  require_positive(touchdown.clearance_m, "touchdown.clearance_m");
  require_positive(touchdown.slip_speed_m_s, "touchdown.slip_speed_m_s");
}

void require_sub_steps(int sub_steps) {
  if (sub_steps < 1 || sub_steps > kMaxSubSteps) {
    throw std::invalid_argument("sub_steps must be in [1, " + std::to_string(kMaxSubSteps) + "]");
  }
}

}  // namespace ambd::plant
