#include "control/dsp/iso14839.hpp"

#include <cmath>

namespace ambd::control {

std::string_view to_string(IsoZone zone) noexcept {
  switch (zone) {
    case IsoZone::kA:
      return "A";
    case IsoZone::kB:
      return "B";
    case IsoZone::kC:
      return "C";
    case IsoZone::kD:
      return "D";
  }
  return "D";
}

IsoZone sensitivity_zone(double peak_sensitivity_db) noexcept {
  if (!(peak_sensitivity_db < 14.0)) return IsoZone::kD;  // NaN lands in D too
  if (peak_sensitivity_db >= 12.0) return IsoZone::kC;
  if (peak_sensitivity_db >= 9.5) return IsoZone::kB;
  return IsoZone::kA;
}

IsoZone displacement_zone(double peak_displacement_m, double min_clearance_m,
                          const DisplacementZoneLimits& limits) noexcept {
  const double fraction = std::abs(peak_displacement_m) / min_clearance_m;
  if (!(fraction < limits.cd)) return IsoZone::kD;
  if (fraction >= limits.bc) return IsoZone::kC;
  if (fraction >= limits.ab) return IsoZone::kB;
  return IsoZone::kA;
}

}  // namespace ambd::control
