#include "control/dsp/first_order.hpp"

#include <numbers>
#include <stdexcept>

namespace ambd::control {
namespace {

bool positive_finite(double v) {
  return std::isfinite(v) && v > 0.0;
}

// (n1 s + n0) / (d1 s + d0) with s = c (1 - q) / (1 + q), normalised to a0 = 1.
FirstOrderCoefficients bilinear(double n1, double n0, double d1, double d0, double c) {
  const double a0 = d1 * c + d0;
  return {(n1 * c + n0) / a0, (n0 - n1 * c) / a0, (d0 - d1 * c) / a0};
}

}  // namespace

FirstOrderSection::FirstOrderSection(const FirstOrderCoefficients& c) : c_(c) {
  if (!std::isfinite(c.b0) || !std::isfinite(c.b1) || !std::isfinite(c.a1)) {
    throw std::invalid_argument("FirstOrderSection: non-finite coefficient");
  }
}

void FirstOrderSection::settle(double x) noexcept {
  const double den = 1.0 + c_.a1;
  if (den == 0.0 || !std::isfinite(x)) {
    reset();
    return;
  }
  const double y = (c_.b0 + c_.b1) / den * x;
  s_ = c_.b1 * x - c_.a1 * y;
  y_ = y;
}

FirstOrderLowPass::FirstOrderLowPass(double corner_rad_s, double ts_s, FirstOrderMethod method)
    : DesignedFirstOrder(ts_s), corner_rad_s_(corner_rad_s), method_(method) {
  if (!positive_finite(corner_rad_s) || !positive_finite(ts_s)) {
    throw std::invalid_argument("FirstOrderLowPass: corner and Ts must be finite and > 0");
  }
  const double wc = corner_rad_s;
  switch (method) {
    case FirstOrderMethod::kTustin:
      section_ = FirstOrderSection(bilinear(0.0, wc, 1.0, wc, 2.0 / ts_s));
      break;
    case FirstOrderMethod::kTustinPrewarped:
      if (!(wc * ts_s < std::numbers::pi)) {
        throw std::invalid_argument("FirstOrderLowPass: prewarped corner must be below pi/Ts");
      }
      section_ = FirstOrderSection(bilinear(0.0, wc, 1.0, wc, wc / std::tan(wc * ts_s / 2.0)));
      break;
    case FirstOrderMethod::kZoh: {
      const double p = std::exp(-wc * ts_s);
      section_ = FirstOrderSection({0.0, 1.0 - p, -p});
      break;
    }
  }
}

LeadLag::LeadLag(double zero_rad_s, double pole_rad_s, double ts_s)
    : DesignedFirstOrder(ts_s), zero_rad_s_(zero_rad_s), pole_rad_s_(pole_rad_s) {
  if (!positive_finite(zero_rad_s) || !positive_finite(pole_rad_s) || !positive_finite(ts_s)) {
    throw std::invalid_argument("LeadLag: zero, pole and Ts must be finite and > 0");
  }
  const double centre = centre_rad_s();
  if (!(centre * ts_s < std::numbers::pi)) {
    throw std::invalid_argument("LeadLag: centre frequency sqrt(wz wp) must be below pi/Ts");
  }
  const double c = centre / std::tan(centre * ts_s / 2.0);
  section_ = FirstOrderSection(bilinear(1.0 / zero_rad_s, 1.0, 1.0 / pole_rad_s, 1.0, c));
}

}  // namespace ambd::control
