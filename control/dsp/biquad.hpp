#pragma once
// Second-order IIR sections and fixed-capacity cascades of them: the runtime form of any
// discrete transfer function designed with transfer_function.hpp (split it into sections with
// second_order_sections.hpp). Stepping is real-time safe: no allocation, no exceptions.
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>

namespace ambd::control {

/// H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2). The default is the identity.
struct BiquadCoefficients {
  double b0 = 1.0;
  double b1 = 0.0;
  double b2 = 0.0;
  double a1 = 0.0;
  double a2 = 0.0;

  [[nodiscard]] bool finite() const noexcept {
    return std::isfinite(b0) && std::isfinite(b1) && std::isfinite(b2) && std::isfinite(a1) &&
           std::isfinite(a2);
  }
  /// H at a complex z (z != 0).
  [[nodiscard]] std::complex<double> evaluate(std::complex<double> z) const noexcept {
    const std::complex<double> q = 1.0 / z;
    return (b0 + q * (b1 + q * b2)) / (1.0 + q * (a1 + q * a2));
  }
  /// Both poles strictly inside the unit circle (Jury conditions on z^2 + a1 z + a2).
  [[nodiscard]] bool stable() const noexcept {
    return std::abs(a2) < 1.0 && std::abs(a1) < 1.0 + a2;
  }
};

/// One second-order section in transposed direct form II: two state variables, the form with
/// the best rounding behaviour for floating point among the direct forms.
///
/// Non-finite input never enters the state: such a sample is rejected (state unchanged, the
/// previous output returned, rejected() counts it). Only an unstable section can overflow its
/// state; then it resets itself to zero, returns the previous output and counts that too.
class Biquad {
 public:
  /// The identity section.
  Biquad() noexcept = default;
  /// Throws std::invalid_argument if a coefficient is non-finite.
  explicit Biquad(const BiquadCoefficients& c) : c_(c) {
    if (!c.finite()) throw std::invalid_argument("Biquad: non-finite coefficient");
  }

  /// Real-time safe: one sample in, one out.
  double step(double x) noexcept {
    if (!std::isfinite(x)) return reject();
    const double y = c_.b0 * x + s1_;
    s1_ = c_.b1 * x - c_.a1 * y + s2_;
    s2_ = c_.b2 * x - c_.a2 * y;
    if (!std::isfinite(y) || !std::isfinite(s1_) || !std::isfinite(s2_)) {
      s1_ = s2_ = 0.0;
      return reject();
    }
    y_ = y;
    return y;
  }

  /// Real-time safe: zero state (as if the input had been 0 forever).
  void reset() noexcept { s1_ = s2_ = y_ = 0.0; }

  /// Real-time safe: the state the section has after the input x has been held forever, so a
  /// section switched on into a constant signal starts without a transient. A section with a
  /// pole at z = 1 has no such state; it is reset to zero instead.
  void settle(double x) noexcept {
    const double den = 1.0 + c_.a1 + c_.a2;
    if (den == 0.0 || !std::isfinite(x)) {
      reset();
      return;
    }
    const double y = (c_.b0 + c_.b1 + c_.b2) / den * x;
    s2_ = c_.b2 * x - c_.a2 * y;
    s1_ = c_.b1 * x - c_.a1 * y + s2_;
    y_ = y;
  }

  /// Real-time safe: new coefficients, keeping the state (a gain change without a reset).
  /// Non-finite coefficients are refused (false) and the old ones kept.
  bool set_coefficients(const BiquadCoefficients& c) noexcept {
    if (!c.finite()) return false;
    c_ = c;
    return true;
  }

  [[nodiscard]] const BiquadCoefficients& coefficients() const noexcept { return c_; }
  /// The last output returned by step().
  [[nodiscard]] double output() const noexcept { return y_; }
  /// Samples rejected since construction (non-finite input or overflow).
  [[nodiscard]] std::uint64_t rejected() const noexcept { return rejected_; }
  [[nodiscard]] std::complex<double> evaluate(std::complex<double> z) const noexcept {
    return c_.evaluate(z);
  }

 private:
  double reject() noexcept {
    ++rejected_;
    return y_;
  }

  BiquadCoefficients c_{};
  double s1_ = 0.0;
  double s2_ = 0.0;
  double y_ = 0.0;
  std::uint64_t rejected_ = 0;
};

/// A cascade of up to MaxSections biquads, fixed capacity so it lives inside a controller
/// without heap memory. H(z) is the product of the sections' transfer functions.
template <std::size_t MaxSections>
class SosFilter {
  static_assert(MaxSections > 0, "SosFilter needs room for at least one section");

 public:
  /// No sections: the identity.
  SosFilter() noexcept = default;

  /// Throws std::length_error if there are more sections than MaxSections and
  /// std::invalid_argument if a coefficient is non-finite.
  explicit SosFilter(std::span<const BiquadCoefficients> sections) {
    if (sections.size() > MaxSections) {
      throw std::length_error("SosFilter: more sections than its capacity");
    }
    for (std::size_t i = 0; i < sections.size(); ++i) sections_[i] = Biquad(sections[i]);
    size_ = sections.size();
  }

  /// Real-time safe: one sample through every section. A non-finite input is rejected at the
  /// entrance (every state unchanged, the previous output returned, counted by rejected()).
  double step(double x) noexcept {
    if (!std::isfinite(x)) {
      ++rejected_;
      return y_;
    }
    double y = x;
    for (std::size_t i = 0; i < size_; ++i) y = sections_[i].step(y);
    y_ = y;
    return y;
  }

  /// Real-time safe: zero state.
  void reset() noexcept {
    for (Biquad& s : sections_) s.reset();
    y_ = 0.0;
  }

  /// Real-time safe: the steady state for the input x held forever (see Biquad::settle).
  void settle(double x) noexcept {
    double y = x;
    for (std::size_t i = 0; i < size_; ++i) {
      sections_[i].settle(y);
      y = sections_[i].output();
    }
    y_ = y;
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return MaxSections; }
  /// Section i < size().
  [[nodiscard]] const Biquad& section(std::size_t i) const noexcept { return sections_[i]; }
  [[nodiscard]] double output() const noexcept { return y_; }
  /// Inputs rejected at the entrance plus samples any section rejected.
  [[nodiscard]] std::uint64_t rejected() const noexcept {
    std::uint64_t n = rejected_;
    for (std::size_t i = 0; i < size_; ++i) n += sections_[i].rejected();
    return n;
  }
  /// The cascade's H at a complex z.
  [[nodiscard]] std::complex<double> evaluate(std::complex<double> z) const noexcept {
    std::complex<double> h = 1.0;
    for (std::size_t i = 0; i < size_; ++i) h *= sections_[i].evaluate(z);
    return h;
  }

 private:
  std::array<Biquad, MaxSections> sections_{};
  std::size_t size_ = 0;
  double y_ = 0.0;
  std::uint64_t rejected_ = 0;
};

}  // namespace ambd::control
