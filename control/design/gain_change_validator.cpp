#include "control/design/gain_change_validator.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "control/controllers/adaptive_notch.hpp"
#include "control/design/format_text.hpp"
#include "control/design/harmonic_stability.hpp"

namespace ambd::control {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

GainChangeVerdict refuse(GainChangeVerdict v, const char* condition, double margin,
                         std::string reason) {
  v.accepted = false;
  v.condition = condition;
  v.margin = margin;
  v.reason = std::move(reason);
  return v;
}

}  // namespace

GainChangeVerdict validate_gain_change(const SampledAxisPlant& plant, const HarmonicDesign& present,
                                       double speed_hz, const GainChange& change,
                                       const GainChangeLimits& limits) {
  GainChangeVerdict v;
  HarmonicDesign d = present;
  if (change.rc_gain_A_per_A) d.rc_params.gain_A_per_A = *change.rc_gain_A_per_A;
  if (change.theta_rad) d.theta_rad = *change.theta_rad;
  if (change.eps_rad_s) d.eps_rad_s = *change.eps_rad_s;

  if (!(std::isfinite(speed_hz) && speed_hz > 0.0)) {
    return refuse(v, "values", 0.0, "no analysis at a speed <= 0: change refused");
  }
  if (change.conical_theta_rad) {
    return refuse(v, "values", 0.0, "a conical theta needs a modal notch (two bearing planes)");
  }
  if (!(std::isfinite(d.rc_params.gain_A_per_A) && d.rc_params.gain_A_per_A >= 0.0)) {
    return refuse(v, "values", 0.0, "K_rc must be finite and >= 0");
  }
  if (const auto why = adaptive_notch_problem({d.ts_s, d.eps_rad_s, d.theta_rad}); !why.empty()) {
    return refuse(v, "values", 0.0, "notch: " + std::string(why));
  }

  if (d.rc) {
    RcConditionOptions o;
    o.speed_hz = speed_hz;
    o.points = 6000;
    const RcCondition rc = evaluate_rc_condition(plant, d, o);
    v.gain_bound_A_per_A = rc.bound_small_gain;
    const double allowed = limits.max_gain_fraction * rc.bound_small_gain;
    const double k = d.rc_params.gain_A_per_A;
    if (limits.gain_bound_decides && k > allowed) {
      return refuse(v, "(32)", allowed / k,
                    format_text("(32): K_rc %.5g A/A exceeds the sampled small-gain bound %.5g A/A "
                                "(x %.2f allowed) at %.1f Hz by %.0f %% (binding near %.0f Hz)",
                                k, rc.bound_small_gain, limits.max_gain_fraction, speed_hz,
                                100.0 * (k / allowed - 1.0),
                                rc.bound_small_gain_rad_s / (2.0 * std::numbers::pi)));
    }
  }

  const PlaneClosedLoop loop(plant, d, speed_hz, limits.model);
  if (d.anf) v.first_order_margin_deg = notch_condition(loop, d.theta_rad).margin_deg;
  v.spectral_radius = loop.spectral_radius(d.theta_rad);
  if (!(v.spectral_radius < 1.0)) {
    return refuse(
        v, "eigenvalues", 1.0 - v.spectral_radius,
        format_text("eigenvalues: max |lambda| = %.9f >= 1 at %.1f Hz with theta %.1f deg, "
                    "eps %.3g rad/s, K_rc %.5g A/A (condition (36) first-order margin %.1f deg)",
                    v.spectral_radius, speed_hz, d.theta_rad * kDeg, d.eps_rad_s,
                    d.rc_params.gain_A_per_A, v.first_order_margin_deg));
  }
  if (d.anf && limits.theta_margin_deg > 0.0) {
    for (double side : {-1.0, 1.0}) {
      const double theta = d.theta_rad + side * limits.theta_margin_deg / kDeg;
      const double r = loop.spectral_radius(theta);
      if (!(r < 1.0)) {
        return refuse(
            v, "theta margin", 1.0 - r,
            format_text("theta margin: theta %.1f deg is stable at %.1f Hz but %.1f deg is "
                        "not (max |lambda| %.9f): less than %.1f deg from the edge",
                        d.theta_rad * kDeg, speed_hz, theta * kDeg, r, limits.theta_margin_deg));
      }
    }
  }
  v.accepted = true;
  v.margin = v.first_order_margin_deg;
  v.reason = format_text(
      "accepted at %.1f Hz: max |lambda| %.9f, K_rc %.5g A/A of bound %.5g A/A, "
      "(36) first-order margin %.1f deg",
      speed_hz, v.spectral_radius, d.rc_params.gain_A_per_A, v.gain_bound_A_per_A,
      v.first_order_margin_deg);
  return v;
}

GainChangeVerdict validate_modal_gain_change(std::span<const ModeUnderChange> modes,
                                             double speed_hz, const GainChange& change,
                                             const GainChangeLimits& limits) {
  if (modes.size() != 2) {
    return refuse({}, "values", 0.0, "a modal check needs the translational and conical modes");
  }
  GainChangeLimits modal_limits = limits;
  modal_limits.gain_bound_decides = false;  // see the header comment
  GainChangeVerdict least;
  for (std::size_t k = 0; k < modes.size(); ++k) {
    GainChange per_mode = change;
    per_mode.theta_rad = k == 0 ? change.theta_rad : change.conical_theta_rad;
    per_mode.conical_theta_rad.reset();
    GainChangeVerdict v =
        validate_gain_change(modes[k].plant, modes[k].design, speed_hz, per_mode, modal_limits);
    v.reason = modes[k].name + " mode: " + v.reason;
    if (!v.accepted) return v;
    if (k == 0 || v.first_order_margin_deg < least.first_order_margin_deg) least = v;
  }
  return least;
}

}  // namespace ambd::control
