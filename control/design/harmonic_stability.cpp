#include "control/design/harmonic_stability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/LU>

namespace ambd::control {
namespace {

using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;

// P_x, P_i of one axis at omega: sampled (ZOH, with the computation delay) or continuous.
std::pair<cd, cd> plant_response(const SampledAxisPlant& p, const HarmonicDesign& d, double w,
                                 LoopReading reading) {
  const bool sampled = reading == LoopReading::kSampled;
  const Eigen::MatrixXcd& a = sampled ? p.a : p.continuous.a;
  const cd x = sampled ? std::polar(1.0, w * p.ts_s) : cd(0.0, w);
  const Eigen::MatrixXcd xi = x * Eigen::MatrixXcd::Identity(a.rows(), a.cols()) - a;
  const Eigen::VectorXcd v = xi.partialPivLu().solve(sampled ? p.b : p.continuous.b);
  const Eigen::RowVectorXcd& cx = sampled ? p.c_x : p.continuous.c_x;
  const Eigen::RowVectorXcd& ci = sampled ? p.c_i : p.continuous.c_i;
  const cd delay = sampled ? std::pow(std::polar(1.0, -w * p.ts_s), d.delay_samples) : cd(1.0);
  return {(cx * v)(0) * delay, (ci * v)(0) * delay};
}

cd pid_response(const HarmonicDesign& d, double w, LoopReading reading) {
  if (reading == LoopReading::kSampled) {
    const PidDifferenceEquation& q = d.pid;
    const cd zi = std::polar(1.0, -w * d.ts_s);
    cd c = q.kp;
    if (q.ki0 != 0.0 || q.ki1 != 0.0) c += (q.ki0 + q.ki1 * zi) / (1.0 - zi);
    if (q.bd != 0.0) c += q.bd * (1.0 - zi) / (1.0 - q.ad * zi);
    return c;
  }
  const PidGains& g = d.pid_gains;
  const cd s(0.0, w);
  cd c = 1.0;
  if (g.ti_s > 0.0) c += 1.0 / (g.ti_s * s);
  if (g.td_s > 0.0) c += g.td_s * s / (g.tf_s * s + 1.0);
  return g.kp_A_per_m * c;
}

// The paper's G_f Q e^{j w T1} in continuous time (G1 = (s + g1_zero) / s, no DC block), with
// the low-frequency shelf B when there is one.
cd continuous_compensator(const RepetitiveControllerParams& r, double w, bool with_q) {
  const cd s(0.0, w);
  cd h = (s + r.g1_zero_rad_s) / s;
  for (int k = 0; k < r.g2_order; ++k)
    h *= (s / r.g2_zero_rad_s + 1.0) / (s / r.g2_pole_rad_s + 1.0);
  if (with_q) {
    for (int k = 0; k < r.q_order; ++k) h *= r.q_corner_rad_s / (s + r.q_corner_rad_s);
  }
  if (r.low_boost != 1.0) {
    h *= (s + r.low_boost * r.low_boost_corner_rad_s) / (s + r.low_boost_corner_rad_s);
  }
  return h * std::polar(1.0, w * r.lead_samples * r.dt_s);
}

// The sampled compensator without Q: the output cascade's sections include Q, so Q is divided
// out with its own Tustin response.
cd sampled_compensator(const HarmonicDesign& d, double w, bool with_q) {
  cd h = rc_compensator_unit_gain(d, w);
  if (!with_q && d.rc_params.q_order > 0) {
    const double c = 2.0 / d.ts_s;
    const cd zi = std::polar(1.0, -w * d.ts_s);
    const double wq = d.rc_params.q_corner_rad_s;
    const cd q = wq * (1.0 + zi) / ((c + wq) + (wq - c) * zi);
    h /= std::pow(q, d.rc_params.q_order);
  }
  return h;
}

bool complex_channel(const SampledAxisPlant& p) {
  return p.a.imag().cwiseAbs().maxCoeff() > 0.0 || p.b.imag().cwiseAbs().maxCoeff() > 0.0 ||
         p.c_x.imag().cwiseAbs().maxCoeff() > 0.0 || p.c_i.imag().cwiseAbs().maxCoeff() > 0.0;
}

double gamma_deg(cd x) {
  double g = std::arg(x) * kDeg;
  if (g < 0.0) g += 360.0;
  return g;
}

}  // namespace

double wrap_deg(double deg) noexcept {
  double a = std::remainder(deg, 360.0);
  if (a <= -180.0) a += 360.0;
  return a;
}

bool ThetaInterval::contains(double theta_deg) const noexcept {
  const double rel = theta_deg - from_deg;
  const double r = rel - 360.0 * std::floor(rel / 360.0);
  return r <= width_deg();
}

AxisSensitivities axis_sensitivities(const SampledAxisPlant& plant, const HarmonicDesign& design,
                                     double w, LoopReading reading) {
  const auto [px, pi] = plant_response(plant, design, w, reading);
  AxisSensitivities s;
  s.loop = pid_response(design, w, reading) * px;
  s.s1 = 1.0 / (1.0 + s.loop);
  s.s0 = pi * s.s1;
  return s;
}

std::complex<double> rc_loop_unit_gain(const SampledAxisPlant& plant, const HarmonicDesign& design,
                                       double w, LoopReading reading, bool with_q) {
  const cd comp = reading == LoopReading::kSampled
                      ? sampled_compensator(design, w, with_q)
                      : continuous_compensator(design.rc_params, w, with_q);
  return comp * axis_sensitivities(plant, design, w, reading).s0;
}

RcCondition evaluate_rc_condition(const SampledAxisPlant& plant, const HarmonicDesign& design,
                                  const RcConditionOptions& o) {
  const bool sampled = o.reading == LoopReading::kSampled;
  const double top = o.to_rad_s > 0.0 ? o.to_rad_s : (sampled ? 0.999 * kPi / design.ts_s : 1e4);
  const double omega = 2.0 * kPi * o.speed_hz;
  const double bottom = o.speed_hz > 0.0 ? std::max(o.from_rad_s, 0.5 * omega) : o.from_rad_s;
  if (!(bottom > 0.0 && top > bottom && o.points >= 2)) {
    throw std::invalid_argument("evaluate_rc_condition: bad frequency range");
  }
  const double af = design.rc_params.forgetting;
  RcCondition r;
  r.gamma_min_deg = 360.0;
  r.gamma_max_deg = 0.0;
  r.phase_margin_deg = std::numeric_limits<double>::infinity();
  r.min_abs_cos = std::numeric_limits<double>::infinity();
  r.bound_pointwise = std::numeric_limits<double>::infinity();
  r.bound_small_gain = std::numeric_limits<double>::infinity();
  // The small-gain bound covers every frequency (the memory loop exists everywhere); with the
  // DC tooth emptied the coefficient below Omega / 2 is a_f (1 - sinc(w / Omega)).
  const double sg_bottom = o.speed_hz > 0.0 ? o.from_rad_s : bottom;
  const double ratio_phase = std::log(top / bottom) / (o.points - 1);
  const double ratio_sg = std::log(top / sg_bottom) / (o.points - 1);
  // A complex channel (a gyroscopic rotor mode) differs at -w from the conjugate of +w: both.
  const int signs = complex_channel(plant) ? 2 : 1;
  for (int k = 0; k < signs * o.points; ++k) {
    const double w = (k < o.points ? 1.0 : -1.0) * bottom * std::exp(ratio_phase * (k % o.points));
    const cd x = rc_loop_unit_gain(plant, design, w, o.reading, o.with_q);
    const double g = gamma_deg(x);
    r.gamma_min_deg = std::min(r.gamma_min_deg, g);
    r.gamma_max_deg = std::max(r.gamma_max_deg, g);
    const double pm = 90.0 - std::abs(g - 180.0);
    if (pm < r.phase_margin_deg) {
      r.phase_margin_deg = pm;
      r.worst_phase_rad_s = w;
    }
    r.max_x = std::max(r.max_x, std::abs(x));
    r.min_abs_cos = std::min(r.min_abs_cos, std::abs(std::cos(g / kDeg)));
    const double pw = -2.0 * x.real() / std::norm(x);
    r.bound_pointwise = std::min(r.bound_pointwise, pw > 0.0 ? pw : 0.0);
  }
  r.phase_ok = r.phase_margin_deg > 0.0;
  r.bound_paper = r.phase_ok ? 2.0 * r.min_abs_cos / r.max_x : 0.0;
  if (o.speed_hz <= 0.0) {
    r.bound_small_gain = r.bound_pointwise;
    return r;
  }
  for (int k = 0; k < signs * o.points; ++k) {
    const double w = (k < o.points ? 1.0 : -1.0) * sg_bottom * std::exp(ratio_sg * (k % o.points));
    const cd x = rc_loop_unit_gain(plant, design, w, o.reading, o.with_q);
    const double q = std::abs(w) / omega;
    const double c = q < 0.5 ? af * (1.0 - std::sin(kPi * q) / (kPi * q)) : af;
    // Largest K with |c + K x| <= 1: K^2 |x|^2 + 2 c K Re x + c^2 - 1 = 0.
    const double n = std::norm(x);
    const double disc = c * c * x.real() * x.real() + n * (1.0 - c * c);
    const double kmax = (-c * x.real() + std::sqrt(std::max(disc, 0.0))) / n;
    if (kmax < r.bound_small_gain) {
      r.bound_small_gain = kmax;
      r.bound_small_gain_rad_s = w;
    }
  }
  return r;
}

std::vector<LeadInterval> rc_lead_range(const SampledAxisPlant& plant, HarmonicDesign design,
                                        const RcConditionOptions& options, double from, double to,
                                        double step) {
  std::vector<LeadInterval> out;
  bool open = false;
  const int n = static_cast<int>(std::floor((to - from) / step + 1e-9));
  RcConditionOptions o = options;
  o.points = std::min(o.points, 4000);
  for (int k = 0; k <= n; ++k) {
    const double lead = from + k * step;
    design.rc_params.lead_samples = lead;
    const bool ok = evaluate_rc_condition(plant, design, o).phase_ok;
    if (ok && !open) out.push_back({lead, lead});
    if (ok) out.back().to_samples = lead;
    open = ok;
  }
  return out;
}

NotchCondition notch_condition(const PlaneClosedLoop& loop, double theta_rad) {
  NotchCondition c;
  c.s1 = loop.notch_sensitivity();
  c.arg_s1_deg = std::arg(c.s1) * kDeg;
  c.optimum_theta_deg = wrap_deg(-c.arg_s1_deg);
  const double theta_deg = theta_rad * kDeg;
  c.margin_deg = 90.0 - std::abs(wrap_deg(c.arg_s1_deg + theta_deg));
  c.paper_printed_margin_deg = 90.0 - std::abs(wrap_deg(c.arg_s1_deg - (theta_deg + 180.0)));
  return c;
}

StiffnessCondition stiffness_condition(const PlaneClosedLoop& loop) {
  StiffnessCondition c;
  c.s2 = loop.stiffness_sensitivity();
  c.arg_s2_deg = gamma_deg(c.s2);
  c.margin_deg = 90.0 - std::abs(c.arg_s2_deg - 180.0);
  const HarmonicDesign& d = loop.design();
  c.applicable = d.gcm && d.gcm_params.form == StiffnessCompensationForm::kResonant;
  return c;
}

namespace {

constexpr double kStableBelow = 1.0 - 1e-12;

struct Scan {
  const PlaneClosedLoop& loop;
  int evaluations = 0;
  double radius(double theta_deg) {
    ++evaluations;
    return loop.spectral_radius(theta_deg / kDeg);
  }
  bool stable(double theta_deg) { return radius(theta_deg) < kStableBelow; }
  // The edge between a stable and an unstable theta, to tol.
  double edge(double stable_deg, double unstable_deg, double tol) {
    while (std::abs(unstable_deg - stable_deg) > tol) {
      const double mid = 0.5 * (stable_deg + unstable_deg);
      (stable(mid) ? stable_deg : unstable_deg) = mid;
    }
    return stable_deg;
  }
};

}  // namespace

ThetaStability theta_stability(const SampledAxisPlant& plant, const HarmonicDesign& design,
                               double speed_hz, const ThetaScanOptions& options) {
  if (!design.anf) throw std::invalid_argument("theta_stability: the design has no notch");
  if (!(options.grid_deg > 0.0 && options.grid_deg <= 90.0 && options.edge_tolerance_deg > 0.0)) {
    throw std::invalid_argument("theta_stability: grid_deg in (0, 90], edge_tolerance_deg > 0");
  }
  const PlaneClosedLoop loop(plant, design, speed_hz, options.model);
  ThetaStability t;
  t.speed_hz = speed_hz;
  t.samples_per_revolution = loop.samples_per_revolution();
  t.rc_harmonics = loop.rc_harmonics();
  t.rc_complete = loop.rc_complete();
  t.s1 = loop.notch_sensitivity();
  const double opt = wrap_deg(-std::arg(t.s1) * kDeg);
  t.first_order = {wrap_deg(opt - 90.0), wrap_deg(opt - 90.0) + 180.0};
  if (t.first_order.from_deg == 180.0) t.first_order = {-180.0, 0.0};

  Scan scan{loop};
  const int m = static_cast<int>(std::round(360.0 / options.grid_deg));
  const double step = 360.0 / m;
  std::vector<double> radius(static_cast<std::size_t>(m));
  std::vector<bool> ok(static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) {
    radius[k] = scan.radius(-180.0 + k * step);
    ok[k] = radius[k] < kStableBelow;
  }
  const auto at = [&](int k) { return ok[static_cast<std::size_t>((k % m + m) % m)]; };
  const int count = static_cast<int>(std::count(ok.begin(), ok.end(), true));
  if (count == m) {
    t.stable.push_back({-180.0, 180.0});
  } else {
    for (int k = 0; k < m; ++k) {
      if (!at(k) || at(k - 1)) continue;  // k starts a run
      int e = k;
      while (at(e + 1)) ++e;
      const double lo = -180.0 + k * step;
      const double hi = -180.0 + e * step;
      const double from = scan.edge(lo, lo - step, options.edge_tolerance_deg);
      const double to = scan.edge(hi, hi + step, options.edge_tolerance_deg);
      const double start = wrap_deg(from) == 180.0 ? -180.0 : wrap_deg(from);
      t.stable.push_back({start, start + (to - from)});
    }
  }
  if (t.stable.empty()) {
    const auto best = std::min_element(radius.begin(), radius.end()) - radius.begin();
    t.theta_deg = wrap_deg(-180.0 + static_cast<double>(best) * step);
    t.spectral_radius = radius[static_cast<std::size_t>(best)];
    return t;
  }
  const auto widest = std::max_element(
      t.stable.begin(), t.stable.end(),
      [](const ThetaInterval& a, const ThetaInterval& b) { return a.width_deg() < b.width_deg(); });
  t.found = true;
  if (widest->width_deg() >= 360.0) {
    t.theta_deg = opt;  // every theta is stable: the first-order optimum
    t.margin_deg = 180.0;
  } else {
    t.theta_deg = wrap_deg(widest->centre_deg());
    t.margin_deg = 0.5 * widest->width_deg();
  }
  t.spectral_radius = scan.radius(t.theta_deg);
  return t;
}

double rc_gain_limit(const PlaneClosedLoop& loop, double theta_rad, double upper) {
  const double eps = loop.design().eps_rad_s;
  auto stable = [&](double k) { return loop.spectral_radius(theta_rad, eps, k) < kStableBelow; };
  double lo = 1e-3 * upper;
  if (!stable(lo)) return 0.0;
  if (stable(upper)) return upper;
  double hi = upper;
  while (hi - lo > 1e-3 * hi) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return lo;
}

std::vector<ThetaStability> theta_schedule(const SampledAxisPlant& plant,
                                           const HarmonicDesign& design, double from_hz,
                                           double to_hz, double step_hz,
                                           const ThetaScanOptions& options) {
  return theta_schedule([&plant](double) { return plant; }, design, from_hz, to_hz, step_hz,
                        options);
}

std::vector<ThetaStability> theta_schedule(const PlantAtSpeed& plant_at,
                                           const HarmonicDesign& design, double from_hz,
                                           double to_hz, double step_hz,
                                           const ThetaScanOptions& options) {
  if (!(from_hz > 0.0 && to_hz >= from_hz && step_hz > 0.0)) {
    throw std::invalid_argument("theta_schedule: need 0 < from_hz <= to_hz and step_hz > 0");
  }
  std::vector<ThetaStability> out;
  const int n = static_cast<int>(std::floor((to_hz - from_hz) / step_hz + 1e-9));
  for (int k = 0; k <= n; ++k) {
    const double f = from_hz + k * step_hz;
    ThetaStability t = theta_stability(plant_at(f), design, f, options);
    if (!out.empty()) {
      const double prev = out.back().theta_deg;
      t.theta_deg = prev + wrap_deg(t.theta_deg - prev);
    }
    out.push_back(t);
  }
  return out;
}

}  // namespace ambd::control
