#include "control/dsp/second_order_sections.hpp"

#include <algorithm>
#include <array>
#include <complex>
#include <limits>
#include <span>
#include <stdexcept>
#include <utility>

#include "control/dsp/polynomial.hpp"

namespace ambd::control {
namespace {

using Complex = std::complex<double>;

// Up to two factors (1 - r q) or q of a section polynomial in q = z^-1, ascending powers.
struct FactorGroup {
  std::array<double, 3> q_poly{1.0, 0.0, 0.0};
  Complex where{};           // the root used for pairing (largest magnitude / positive imaginary)
  bool at_infinity = false;  // a pure-delay group: pairs with anything, last
};

std::vector<double> trimmed(const std::vector<double>& p) {
  std::vector<double> out = p;
  while (out.size() > 1 && out.back() == 0.0) out.pop_back();
  return out;
}

// (1 - r1 q)(1 - r2 q) for a conjugate pair r, conj(r): 1 - 2 Re(r) q + |r|^2 q^2.
FactorGroup conjugate_pair(Complex r) {
  FactorGroup g;
  g.q_poly = {1.0, -2.0 * r.real(), std::norm(r)};
  g.where = Complex(r.real(), std::abs(r.imag()));
  return g;
}

FactorGroup real_pair(double r1, double r2) {
  FactorGroup g;
  g.q_poly = {1.0, -(r1 + r2), r1 * r2};
  g.where = std::abs(r1) >= std::abs(r2) ? r1 : r2;
  return g;
}

FactorGroup real_single(double r) {
  FactorGroup g;
  g.q_poly = {1.0, -r, 0.0};
  g.where = r;
  return g;
}

// Groups roots into conjugate pairs and pairs of reals (the reals taken in order of decreasing
// magnitude, so that roots near the unit circle share a section); one real may be left alone.
// `delays` factors q are appended, first combined with a lone real, then in pairs.
std::vector<FactorGroup> group_roots(const std::vector<Complex>& roots, std::size_t delays) {
  std::vector<FactorGroup> groups;
  std::vector<double> reals;
  std::vector<bool> used(roots.size(), false);
  for (std::size_t i = 0; i < roots.size(); ++i) {
    if (used[i]) continue;
    if (roots[i].imag() == 0.0) {
      reals.push_back(roots[i].real());
      used[i] = true;
      continue;
    }
    // Find the conjugate partner (exact for eigenvalues of a real matrix; nearest otherwise).
    std::size_t partner = roots.size();
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < roots.size(); ++j) {
      if (j == i || used[j] || roots[j].imag() == 0.0) continue;
      const double d = std::abs(roots[j] - std::conj(roots[i]));
      if (d < best) {
        best = d;
        partner = j;
      }
    }
    if (partner == roots.size()) {
      throw std::invalid_argument("to_second_order_sections: complex root without conjugate");
    }
    used[i] = used[partner] = true;
    groups.push_back(conjugate_pair(roots[i]));
  }
  std::sort(reals.begin(), reals.end(),
            [](double x, double y) { return std::abs(x) > std::abs(y); });
  std::size_t k = 0;
  for (; k + 1 < reals.size(); k += 2) groups.push_back(real_pair(reals[k], reals[k + 1]));
  if (k < reals.size()) {
    FactorGroup g = real_single(reals[k]);
    if (delays > 0) {  // r q factor: (1 - r q) q = q - r q^2
      g.q_poly = {0.0, 1.0, -reals[k]};
      --delays;
    }
    groups.push_back(g);
  }
  for (; delays >= 2; delays -= 2) {
    FactorGroup g;
    g.q_poly = {0.0, 0.0, 1.0};
    g.at_infinity = true;
    groups.push_back(g);
  }
  if (delays == 1) {
    FactorGroup g;
    g.q_poly = {0.0, 1.0, 0.0};
    g.at_infinity = true;
    groups.push_back(g);
  }
  return groups;
}

// The roots of p (highest power first), with the roots at exactly z = 1 and z = -1 divided out
// first. Such roots are common (Tustin puts n - m zeros at z = -1, integrators a pole at
// z = 1) and often multiple, and a k-fold root comes out of the companion matrix scattered by
// about eps^(1/k): 1e-2 for the 8 Nyquist zeros of an 8th-order low-pass. A root counts as
// exact when p(+-1) is at rounding level, so distinct roots are never merged in practice.
std::vector<Complex> roots_with_unit_roots_deflated(std::vector<double> p) {
  std::vector<Complex> out;
  for (const double r : {1.0, -1.0}) {
    while (p.size() > 1) {
      double value = 0.0;
      double scale = 0.0;
      double power = 1.0;
      for (auto it = p.rbegin(); it != p.rend(); ++it, power *= r) {
        value += *it * power;
        scale += std::abs(*it);
      }
      const double tolerance =
          8.0 * static_cast<double>(p.size()) * std::numeric_limits<double>::epsilon() * scale;
      if (std::abs(value) > tolerance) break;
      std::vector<double> quotient(p.size() - 1);  // synthetic division by (z - r)
      double acc = 0.0;
      for (std::size_t i = 0; i + 1 < p.size(); ++i) {
        acc = p[i] + r * acc;
        quotient[i] = acc;
      }
      p = std::move(quotient);
      out.emplace_back(r, 0.0);
    }
  }
  const std::vector<Complex> rest = poly::roots(p);
  out.insert(out.end(), rest.begin(), rest.end());
  return out;
}

}  // namespace

std::vector<BiquadCoefficients> to_second_order_sections(const DiscreteTf& h) {
  const std::vector<double> b = trimmed(h.b());
  const std::vector<double> a = trimmed(h.a());  // a[0] == 1 (DiscreteTf normalises)

  std::size_t delays = 0;
  while (delays < b.size() && b[delays] == 0.0) ++delays;
  if (delays == b.size()) return {BiquadCoefficients{0.0, 0.0, 0.0, 0.0, 0.0}};
  const double gain = b[delays];

  // Roots in z of b[delays] z^m + ... and of z^n + a1 z^(n-1) + ...: b(q) = gain q^delays
  // prod (1 - z_i q), a(q) = prod (1 - p_i q).
  const std::vector<double> b_rest(b.begin() + static_cast<std::ptrdiff_t>(delays), b.end());
  std::vector<FactorGroup> zeros = group_roots(roots_with_unit_roots_deflated(b_rest), delays);
  std::vector<FactorGroup> poles = group_roots(roots_with_unit_roots_deflated(a), 0);

  // Poles nearest the unit circle choose their zeros first.
  std::sort(poles.begin(), poles.end(), [](const FactorGroup& x, const FactorGroup& y) {
    return std::abs(x.where) > std::abs(y.where);
  });
  const std::size_t count = std::max<std::size_t>({1, poles.size(), zeros.size()});
  poles.resize(count);  // padding groups are the factor 1

  std::vector<BiquadCoefficients> sections;
  std::vector<bool> taken(zeros.size(), false);
  for (const FactorGroup& p : poles) {
    std::size_t choice = zeros.size();
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < zeros.size(); ++j) {
      if (taken[j]) continue;
      const double d = zeros[j].at_infinity ? std::numeric_limits<double>::max()
                                            : std::abs(zeros[j].where - p.where);
      if (choice == zeros.size() || d < best) {
        best = d;
        choice = j;
      }
    }
    BiquadCoefficients s;
    if (choice < zeros.size()) {
      taken[choice] = true;
      s.b0 = zeros[choice].q_poly[0];
      s.b1 = zeros[choice].q_poly[1];
      s.b2 = zeros[choice].q_poly[2];
    }
    s.a1 = p.q_poly[1];
    s.a2 = p.q_poly[2];
    sections.push_back(s);
  }
  // scipy's order: the sections with poles nearest the unit circle last; the gain first.
  std::reverse(sections.begin(), sections.end());
  sections.front().b0 *= gain;
  sections.front().b1 *= gain;
  sections.front().b2 *= gain;
  return sections;
}

}  // namespace ambd::control
