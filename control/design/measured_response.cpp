#include "control/design/measured_response.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "control/dsp/decibel.hpp"

namespace ambd::control {
namespace {

using C = std::complex<double>;

struct Spread {
  double coherence = 0.0;
  double db_stderr = 0.0;
  double deg_stderr = 0.0;
};

// The ratio num/den block by block against the whole run's ratio: coherence of num against
// den, and the standard errors of its level and phase.
template <typename Num, typename Den>
Spread spread_of(const SineCorrelation& c, Num num, Den den, C whole) {
  Spread s;
  const std::uint32_t n = c.blocks;
  C cross{};
  double num_power = 0.0;
  double den_power = 0.0;
  double db_sq = 0.0;
  double deg_sq = 0.0;
  for (std::uint32_t b = 0; b < n; ++b) {
    const C y = num(b);
    const C d = den(b);
    cross += y * std::conj(d);
    num_power += std::norm(y);
    den_power += std::norm(d);
    const C ratio = y / d;
    const double ddb = db(std::abs(ratio)) - db(std::abs(whole));
    const double ddeg = std::arg(ratio / whole) * 180.0 / std::numbers::pi;
    db_sq += ddb * ddb;
    deg_sq += ddeg * ddeg;
  }
  s.coherence =
      num_power > 0.0 && den_power > 0.0 ? std::norm(cross) / (num_power * den_power) : 0.0;
  // The sample standard deviation over n blocks, over sqrt(n): the mean's standard error.
  const double dof = n > 1 ? static_cast<double>(n - 1) : 1.0;
  s.db_stderr = std::sqrt(db_sq / dof / n);
  s.deg_stderr = std::sqrt(deg_sq / dof / n);
  return s;
}

}  // namespace

MeasuredResponse estimate_response(const SineCorrelation& c, bool sensitivity_test) {
  MeasuredResponse r;
  r.frequency_hz = c.frequency_hz;
  const std::uint32_t all = c.blocks;
  auto d = [&c](std::uint32_t b) { return c.phasor(SineChannel::kExcitation, b); };
  auto x = [&c](std::uint32_t b) { return c.phasor(SineChannel::kDisplacement, b); };
  auto i = [&c](std::uint32_t b) { return c.phasor(SineChannel::kCurrent, b); };
  if (std::abs(d(all)) == 0.0 || c.blocks == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    r.sensitivity = r.complementary = r.open_loop = r.plant = C{nan, nan};
    return r;
  }
  r.plant = x(all) / i(all);
  const Spread g = spread_of(c, x, i, r.plant);
  r.plant_coherence = g.coherence;
  r.plant_db_stderr = g.db_stderr;
  r.plant_deg_stderr = g.deg_stderr;
  Spread s;
  if (sensitivity_test) {
    auto e = [&](std::uint32_t b) { return x(b) + d(b); };
    r.sensitivity = e(all) / d(all);
    r.complementary = -x(all) / d(all);
    r.open_loop = -x(all) / e(all);
    s = spread_of(c, e, d, r.sensitivity);
  } else {
    r.sensitivity = i(all) / d(all);
    r.complementary = 1.0 - r.sensitivity;
    r.open_loop = r.complementary / r.sensitivity;
    s = spread_of(c, i, d, r.sensitivity);
  }
  r.sensitivity_coherence = s.coherence;
  r.sensitivity_db_stderr = s.db_stderr;
  r.sensitivity_deg_stderr = s.deg_stderr;
  return r;
}

}  // namespace ambd::control
