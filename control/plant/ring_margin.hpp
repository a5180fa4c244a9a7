#pragma once
// How far inside the touchdown ring a contact-free exact step must start and end so that the
// rotor cannot have reached the ring in between (where the exact step would have missed the
// contact force).
#include <cmath>
#include <limits>

namespace ambd::plant {

/// The margin [m] for one period dt_s, given a bound on the excursion's acceleration at a
/// ring plane, |p''| <= alpha r_max + beta, valid whenever the excursion stays within r_max
/// over the period (alpha [1/s^2] from the bearing's negative stiffness, beta [m/s^2] from
/// currents, unbalance, gravity and, for a tilting rotor, the gyroscopic term).
///
/// Why: p(t) departs from the chord between its end points by at most sup|p''| dt^2 / 8, and
/// the chord stays within the larger end radius. With both ends within clearance - margin,
/// margin = (alpha clearance + beta) dt^2 / 8, a largest excursion r_max > clearance would
/// need r_max - clearance <= alpha dt^2 / 8 (r_max - clearance), impossible while
/// alpha dt^2 / 8 < 1: the whole period stays within the clearance, so no contact force
/// acted. Returns +infinity (no exact step) when that condition fails or a bound is not
/// finite. Real-time safe.
[[nodiscard]] inline double ring_margin_m(double alpha_per_s2, double beta_m_s2, double clearance_m,
                                          double dt_s) noexcept {
  const double k = dt_s * dt_s / 8.0;
  const double margin_m = (alpha_per_s2 * clearance_m + beta_m_s2) * k;
  if (!(alpha_per_s2 * k < 1.0) || !std::isfinite(margin_m)) {
    return std::numeric_limits<double>::infinity();
  }
  return margin_m;
}

}  // namespace ambd::plant
