#pragma once
// Standard normal deviates for the sensor noise: the ziggurat method on a seeded
// std::mt19937_64, several times cheaper than std::normal_distribution (a log and a square
// root per pair of deviates) and, unlike it, the same sequence with every standard library.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>

namespace ambd::plant {

/// The ziggurat's layers for f(x) = exp(-x^2 / 2): x[0] = v / f(r) (the base layer's width,
/// with the tail folded in), x[1] = r, x[i + 1] from equal layer areas v, x[256] = 0;
/// f[i] = f(x[i]); ratio[i] = x[i + 1] / x[i] (the fast acceptance bound).
struct ZigguratTable {
  static constexpr int kLayers = 256;
  static constexpr double kR = 3.6541528853610088;
  std::array<double, kLayers + 1> x{};
  std::array<double, kLayers + 1> f{};
  std::array<double, kLayers> ratio{};
};

/// Built on first use, by the first NormalGenerator's construction (no allocation).
[[nodiscard]] const ZigguratTable& ziggurat_table() noexcept;

/// Marsaglia and Tsang's ziggurat (J. Stat. Software 5(8), 2000) with 256 layers, with the
/// layer index and the abscissa taken from separate bits of one 64-bit draw (Doornik, 2005:
/// the original shares bits between them, which correlates successive deviates).
///
/// Distribution: exactly normal up to the resolution of the abscissa, 2^-52 of a layer's
/// width (a 53-bit uniform in [-1, 1)); the tail beyond r = 3.654 comes from Marsaglia's
/// exact tail method, so there is no truncation (tests: moments, a Kolmogorov-Smirnov
/// distance against the normal CDF over 10^6 deviates, the tail mass beyond r and 5). One
/// 64-bit draw per deviate 99 % of the time. Determinism: the sequence is a function of the
/// seed and of this code (and of the platform's exp and log, used by the table and by the
/// 1 % of draws that reach a layer's edge or the tail).
class NormalGenerator {
 public:
  /// Construction builds the shared table if no generator has yet (not real-time safe).
  explicit NormalGenerator(std::uint64_t seed) noexcept : rng_(seed), table_(&ziggurat_table()) {}

  /// Real-time safe. The next N(0, 1) deviate. The common case (a point inside a layer's
  /// core) inline; the layer edges and the tail out of line.
  [[nodiscard]] double operator()() noexcept {
    const std::uint64_t bits = rng_();
    const auto layer = static_cast<std::size_t>(bits & 0xFFU);
    const double u = signed_unit(bits);
    if (std::abs(u) < table_->ratio[layer]) return u * table_->x[layer];
    return edge_or_tail(layer, u);
  }

 private:
  /// 53-bit uniform in [-1, 1) from bits 11..63 (the layer index uses bits 0..7).
  [[nodiscard]] static double signed_unit(std::uint64_t bits) noexcept {
    return static_cast<double>(bits >> 11) * 0x1.0p-52 - 1.0;
  }
  /// The rest of one try from (layer, u), and further tries if it rejects.
  [[nodiscard]] double edge_or_tail(std::size_t layer, double u) noexcept;

  std::mt19937_64 rng_;
  const ZigguratTable* table_;
};

}  // namespace ambd::plant
