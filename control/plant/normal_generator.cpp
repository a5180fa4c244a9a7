#include "control/plant/normal_generator.hpp"

#include <cmath>
#include <numbers>

namespace ambd::plant {
namespace {

double density(double x) {
  return std::exp(-0.5 * x * x);
}

ZigguratTable make_table() {
  ZigguratTable t;
  constexpr int n = ZigguratTable::kLayers;
  const double r = ZigguratTable::kR;
  // Area of each layer: the base rectangle r f(r) plus the tail beyond r.
  const double v =
      r * density(r) + std::sqrt(0.5 * std::numbers::pi) * std::erfc(r / std::numbers::sqrt2);
  t.x[0] = v / density(r);
  t.x[1] = r;
  for (int i = 1; i < n - 1; ++i) {
    t.x[static_cast<std::size_t>(i) + 1] =
        std::sqrt(-2.0 * std::log(v / t.x[static_cast<std::size_t>(i)] +
                                  density(t.x[static_cast<std::size_t>(i)])));
  }
  t.x[n] = 0.0;  // the recursion lands there to rounding (the top layer closes at f = 1)
  for (std::size_t i = 0; i <= static_cast<std::size_t>(n); ++i) t.f[i] = density(t.x[i]);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) t.ratio[i] = t.x[i + 1] / t.x[i];
  return t;
}

/// 53-bit uniform in [0, 1).
double unit(std::uint64_t bits) noexcept {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

}  // namespace

const ZigguratTable& ziggurat_table() noexcept {
  // A function-local static: safe whatever the order of static initialisation.
  static const ZigguratTable table = make_table();
  return table;
}

double NormalGenerator::edge_or_tail(std::size_t layer, double u) noexcept {
  const ZigguratTable& t = *table_;
  for (;;) {
    if (layer == 0) {
      // Tail beyond r (Marsaglia 1964): exact, two uniforms in (0, 1] per try.
      double a = 0.0;
      double b = 0.0;
      do {
        a = -std::log(1.0 - unit(rng_())) / ZigguratTable::kR;
        b = -std::log(1.0 - unit(rng_()));
      } while (2.0 * b < a * a);
      return u < 0.0 ? -(ZigguratTable::kR + a) : ZigguratTable::kR + a;
    }
    const double x = u * t.x[layer];
    // The wedge between the core and the layer's outer edge: accept under the curve.
    if (t.f[layer] + unit(rng_()) * (t.f[layer + 1] - t.f[layer]) < density(x)) return x;
    // Rejected: a fresh try from the top.
    const std::uint64_t bits = rng_();
    layer = static_cast<std::size_t>(bits & 0xFFU);
    u = signed_unit(bits);
    if (std::abs(u) < t.ratio[layer]) return u * t.x[layer];
  }
}

}  // namespace ambd::plant
