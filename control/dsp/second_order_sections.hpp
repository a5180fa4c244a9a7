#pragma once
// Splitting a discrete transfer function into second-order sections for the runtime cascade.
// Analysis-time: allocates, throws std::invalid_argument on a transfer function it cannot split.
#include <cstddef>
#include <vector>

#include "control/dsp/biquad.hpp"
#include "control/dsp/transfer_function.hpp"

namespace ambd::control {

/// Factors H(z) into biquads whose product is H (up to rounding), for a transposed-direct-form
/// cascade: a high-order direct form is numerically fragile, a cascade of sections is not.
///
/// Poles and zeros are the roots of a and b (in z), with roots at exactly z = +-1 (Tustin's
/// Nyquist zeros, integrator poles) divided out first so that multiple ones stay exact; complex-
/// conjugate pairs stay together, real
/// roots are paired in sorted order. Pole pairs are taken nearest to the unit circle first and
/// each is given the zero pair nearest to it (the pairing of scipy's zpk2sos), which keeps every
/// section's gain moderate. Leading zeros of b (pure delays, b0 = 0 after a ZOH) become z^-1
/// factors of the numerators. The overall gain goes into the first section. The result has
/// ceil((max(len(a), len(b)) - 1) / 2) sections (at least one); a constant H gives one section
/// {b0 = gain}. Trailing zero coefficients of a and b are ignored.
[[nodiscard]] std::vector<BiquadCoefficients> to_second_order_sections(const DiscreteTf& h);

/// The runtime cascade of h. Throws std::length_error if h needs more than MaxSections sections.
template <std::size_t MaxSections>
[[nodiscard]] SosFilter<MaxSections> make_sos_filter(const DiscreteTf& h) {
  const std::vector<BiquadCoefficients> sections = to_second_order_sections(h);
  return SosFilter<MaxSections>(sections);
}

}  // namespace ambd::control
