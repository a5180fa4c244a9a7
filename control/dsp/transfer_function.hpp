#pragma once
// SISO transfer functions and their discretisation, for design and analysis. Everything here
// may allocate and throws std::invalid_argument on bad input: build filters with it at start-up
// or on a parameter change, then run them with the real-time types of biquad.hpp and
// first_order.hpp. Related: second_order_sections.hpp splits a DiscreteTf into biquads for
// SosFilter; state_space.hpp holds the StateSpace model (ZOH, frequency response) used for
// loop analysis.
#include <complex>
#include <vector>

namespace ambd::control {

/// H(s) = N(s) / D(s), coefficients highest power of s first: {1, 2} is s + 2.
class ContinuousTf {
 public:
  /// Leading zero coefficients are dropped. Throws std::invalid_argument if a coefficient is
  /// non-finite or the denominator is zero. Improper transfer functions (a PD, say) are allowed
  /// here; the discretisations below reject them.
  ContinuousTf(std::vector<double> num, std::vector<double> den);

  [[nodiscard]] const std::vector<double>& num() const noexcept { return num_; }
  [[nodiscard]] const std::vector<double>& den() const noexcept { return den_; }
  /// Degree of the denominator (the number of poles).
  [[nodiscard]] std::size_t order() const noexcept { return den_.size() - 1; }
  /// True if deg N <= deg D (realisable without prediction).
  [[nodiscard]] bool proper() const noexcept { return num_.size() <= den_.size(); }

  /// H at a complex s.
  [[nodiscard]] std::complex<double> evaluate(std::complex<double> s) const;
  /// H(j omega).
  [[nodiscard]] std::complex<double> frequency_response(double omega_rad_s) const;

 private:
  std::vector<double> num_;
  std::vector<double> den_;
};

/// H(z) = (b0 + b1 z^-1 + ... + bm z^-m) / (1 + a1 z^-1 + ... + an z^-n), sampled every ts_s.
/// The difference equation is y_k = sum b_i x_{k-i} - sum_{i>=1} a_i y_{k-i}.
class DiscreteTf {
 public:
  /// a[0] must be non-zero; both polynomials are divided by it so that a()[0] == 1. Throws
  /// std::invalid_argument on non-finite coefficients, a[0] == 0 or ts_s not finite and > 0.
  DiscreteTf(std::vector<double> b, std::vector<double> a, double ts_s);

  [[nodiscard]] const std::vector<double>& b() const noexcept { return b_; }
  [[nodiscard]] const std::vector<double>& a() const noexcept { return a_; }
  [[nodiscard]] double ts_s() const noexcept { return ts_s_; }

  /// H at a complex z (z != 0).
  [[nodiscard]] std::complex<double> evaluate(std::complex<double> z) const;
  /// H(e^{j omega Ts}).
  [[nodiscard]] std::complex<double> frequency_response(double omega_rad_s) const;

 private:
  std::vector<double> b_;
  std::vector<double> a_;
  double ts_s_;
};

/// Bilinear (Tustin) discretisation s = c (1 - z^-1) / (1 + z^-1) of a proper H(s) of any order,
/// by polynomial substitution. c = 2/Ts without prewarping (prewarp_rad_s == 0); otherwise
/// c = w / tan(w Ts / 2), which makes H(e^{j w Ts}) equal H(j w) exactly at w = prewarp_rad_s
/// (and at DC either way). Throws std::invalid_argument if H is improper, Ts is not positive, or
/// the prewarp frequency is negative or not below the Nyquist frequency pi / Ts.
[[nodiscard]] DiscreteTf tustin(const ContinuousTf& h, double ts_s, double prewarp_rad_s = 0.0);

/// Exact zero-order-hold discretisation: for an input held constant over each sample interval,
/// the discrete output equals the continuous output at the sampling instants. Computed from the
/// controllable canonical state space (A, B) with exp([[A, B], [0, 0]] Ts); the denominator is
/// det(zI - Ad), the numerator follows from the Markov parameters C Ad^k Bd (see
/// to_discrete_tf in state_space.hpp). b0 equals the feedthrough D,
/// so a strictly proper H gives b0 = 0 (the held input reaches the output one sample later). Throws
/// std::invalid_argument if H is improper or Ts not positive.
[[nodiscard]] DiscreteTf zoh(const ContinuousTf& h, double ts_s);

}  // namespace ambd::control
