#include "control/design/frequency_response.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ambd::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
/// Local maxima of |S| on the grid that get refined; more than one so that a slightly lower
/// grid sample of a sharper hump can still win after refinement.
constexpr std::size_t kPeaksRefined = 8;

void check_range(double omega_min_rad_s, double omega_max_rad_s, std::size_t points) {
  if (!(std::isfinite(omega_min_rad_s) && std::isfinite(omega_max_rad_s) && omega_min_rad_s > 0.0 &&
        omega_min_rad_s < omega_max_rad_s)) {
    throw std::invalid_argument("frequency range must satisfy 0 < omega_min < omega_max");
  }
  if (points < 3) throw std::invalid_argument("frequency grid needs at least 3 points");
}

std::complex<double> evaluate(const LoopGain& loop_gain, double omega_rad_s) {
  const std::complex<double> l = loop_gain(omega_rad_s);
  if (!(std::isfinite(l.real()) && std::isfinite(l.imag()))) {
    throw std::domain_error("loop gain is not finite at omega = " + std::to_string(omega_rad_s) +
                            " rad/s");
  }
  return l;
}

/// Bisects u = log(omega) in [u_a, u_b], where side(L) is true at u_a and false at u_b, down to
/// adjacent doubles. Returns the end on the `true` side.
template <class Side>
double bisect_log(const LoopGain& loop_gain, double u_a, double u_b, Side side) {
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (u_a + u_b);
    if (mid == u_a || mid == u_b) break;
    (side(evaluate(loop_gain, std::exp(mid))) ? u_a : u_b) = mid;
  }
  return u_a;
}

/// Golden-section search for the largest |S| over u in [u_lo, u_hi]; returns (u, |S|) of the
/// best point evaluated.
std::pair<double, double> refine_peak(const LoopGain& loop_gain, double u_lo, double u_hi) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  auto s_abs = [&](double u) { return std::abs(sensitivity(evaluate(loop_gain, std::exp(u)))); };
  double a = u_lo;
  double b = u_hi;
  double c = b - g * (b - a);
  double d = a + g * (b - a);
  double fc = s_abs(c);
  double fd = s_abs(d);
  // The peak value is flat to first order, so |S| stops changing near sqrt(eps) in u; stop
  // a little below that.
  for (int i = 0; i < 200 && (b - a) > 1e-10 * std::max(1.0, std::abs(a)); ++i) {
    if (fc >= fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = s_abs(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = s_abs(d);
    }
  }
  return fc >= fd ? std::pair{c, fc} : std::pair{d, fd};
}

GainMargin gain_margin_at(double omega_rad_s, std::complex<double> l) {
  const double factor = 1.0 / std::abs(l);
  return {omega_rad_s, omega_rad_s / kTwoPi, factor, db(factor)};
}

}  // namespace

std::vector<double> log_frequency_grid(double omega_min_rad_s, double omega_max_rad_s,
                                       std::size_t points) {
  check_range(omega_min_rad_s, omega_max_rad_s, points);
  const double u_min = std::log(omega_min_rad_s);
  const double step = (std::log(omega_max_rad_s) - u_min) / static_cast<double>(points - 1);
  std::vector<double> grid(points);
  for (std::size_t i = 0; i < points; ++i)
    grid[i] = std::exp(u_min + step * static_cast<double>(i));
  grid.front() = omega_min_rad_s;
  grid.back() = omega_max_rad_s;
  return grid;
}

LoopFigures loop_figures(const LoopGain& loop_gain, double omega_min_rad_s, double omega_max_rad_s,
                         std::size_t points) {
  const std::vector<double> omega = log_frequency_grid(omega_min_rad_s, omega_max_rad_s, points);
  std::vector<double> u(points);
  std::vector<std::complex<double>> l(points);
  for (std::size_t i = 0; i < points; ++i) {
    u[i] = std::log(omega[i]);
    l[i] = evaluate(loop_gain, omega[i]);
  }
  LoopFigures out;

  // Gain crossover: the highest downward passage of |L| through 1.
  out.crossover_rad_s = out.crossover_hz = out.phase_margin_deg = kNaN;
  auto above_one = [](std::complex<double> v) { return std::abs(v) >= 1.0; };
  for (std::size_t i = points - 1; i-- > 0;) {
    if (above_one(l[i]) && !above_one(l[i + 1])) {
      const double omega_c = std::exp(bisect_log(loop_gain, u[i], u[i + 1], above_one));
      out.has_crossover = true;
      out.crossover_rad_s = omega_c;
      out.crossover_hz = omega_c / kTwoPi;
      // arg(-L) = arg(L) + 180 deg, wrapped to (-180, 180].
      out.phase_margin_deg = std::arg(-evaluate(loop_gain, omega_c)) * kDegPerRad;
      break;
    }
  }

  // Phase crossings: Im L changes sign while Re L < 0.
  auto upper_half = [](std::complex<double> v) { return v.imag() >= 0.0; };
  for (std::size_t i = 0; i + 1 < points; ++i) {
    if (upper_half(l[i]) == upper_half(l[i + 1])) continue;
    const bool start_side = upper_half(l[i]);
    const double u_x = bisect_log(loop_gain, u[i], u[i + 1], [&](std::complex<double> v) {
      return upper_half(v) == start_side;
    });
    const double omega_x = std::exp(u_x);
    const std::complex<double> l_x = evaluate(loop_gain, omega_x);
    if (l_x.real() < 0.0) out.phase_crossings.push_back(gain_margin_at(omega_x, l_x));
  }
  for (const GainMargin& m : out.phase_crossings) {
    if (m.factor < 1.0) {
      if (!out.lower_gain_margin || m.factor > out.lower_gain_margin->factor) {
        out.lower_gain_margin = m;
      }
    } else if (!out.upper_gain_margin || m.factor < out.upper_gain_margin->factor) {
      out.upper_gain_margin = m;
    }
  }

  // Peak sensitivity: refine the largest local maxima of |S| on the grid.
  std::vector<double> s_abs(points);
  for (std::size_t i = 0; i < points; ++i) s_abs[i] = std::abs(sensitivity(l[i]));
  std::vector<std::size_t> maxima;
  for (std::size_t i = 0; i < points; ++i) {
    const bool left_ok = i == 0 || s_abs[i] >= s_abs[i - 1];
    const bool right_ok = i + 1 == points || s_abs[i] >= s_abs[i + 1];
    if (left_ok && right_ok) maxima.push_back(i);
  }
  const std::size_t refined = std::min(kPeaksRefined, maxima.size());
  std::partial_sort(maxima.begin(), maxima.begin() + static_cast<std::ptrdiff_t>(refined),
                    maxima.end(),
                    [&](std::size_t a, std::size_t b) { return s_abs[a] > s_abs[b]; });
  double best_u = u[maxima.front()];
  double best_s = s_abs[maxima.front()];
  for (std::size_t k = 0; k < refined; ++k) {
    const std::size_t i = maxima[k];
    const auto [u_peak, s_peak] =
        refine_peak(loop_gain, u[i == 0 ? 0 : i - 1], u[std::min(i + 1, points - 1)]);
    if (s_peak > best_s) {
      best_u = u_peak;
      best_s = s_peak;
    }
  }
  const double end_tolerance = 1e-6 * (u[1] - u[0]);
  out.peak_at_range_end = best_u - u.front() <= end_tolerance || u.back() - best_u <= end_tolerance;
  out.peak_sensitivity = best_s;
  out.peak_sensitivity_db = db(best_s);
  out.peak_sensitivity_rad_s = std::exp(best_u);
  out.peak_sensitivity_hz = out.peak_sensitivity_rad_s / kTwoPi;
  out.sensitivity_zone = sensitivity_zone(out.peak_sensitivity_db);
  return out;
}

}  // namespace ambd::control
