#pragma once
// First-order runtime filters: a low-pass (the repetitive controller's Q, measurement
// smoothing) and a lead-lag (phase compensation such as paper A's G2). Stepping is real-time
// safe; construction computes the coefficients once and throws std::invalid_argument on bad
// parameters.
#include <cmath>
#include <complex>
#include <cstdint>

namespace ambd::control {

/// H(z) = (b0 + b1 z^-1) / (1 + a1 z^-1). The default is the identity.
struct FirstOrderCoefficients {
  double b0 = 1.0;
  double b1 = 0.0;
  double a1 = 0.0;

  [[nodiscard]] std::complex<double> evaluate(std::complex<double> z) const noexcept {
    const std::complex<double> q = 1.0 / z;
    return (b0 + b1 * q) / (1.0 + a1 * q);
  }
};

/// One first-order section in transposed direct form II (one state variable). Non-finite input
/// is rejected like Biquad's: state unchanged, previous output returned, rejected() counts it.
class FirstOrderSection {
 public:
  FirstOrderSection() noexcept = default;
  /// Throws std::invalid_argument if a coefficient is non-finite.
  explicit FirstOrderSection(const FirstOrderCoefficients& c);

  /// Real-time safe: one sample in, one out.
  double step(double x) noexcept {
    if (!std::isfinite(x)) {
      ++rejected_;
      return y_;
    }
    const double y = c_.b0 * x + s_;
    const double s = c_.b1 * x - c_.a1 * y;
    if (!std::isfinite(y) || !std::isfinite(s)) {  // only an unstable section overflows
      s_ = 0.0;
      ++rejected_;
      return y_;
    }
    s_ = s;
    y_ = y;
    return y;
  }
  /// Real-time safe: zero state.
  void reset() noexcept { s_ = y_ = 0.0; }
  /// Real-time safe: the state after the input x has been held forever (zero state if the
  /// section has a pole at z = 1).
  void settle(double x) noexcept;

  [[nodiscard]] const FirstOrderCoefficients& coefficients() const noexcept { return c_; }
  [[nodiscard]] double output() const noexcept { return y_; }
  [[nodiscard]] std::uint64_t rejected() const noexcept { return rejected_; }
  [[nodiscard]] std::complex<double> evaluate(std::complex<double> z) const noexcept {
    return c_.evaluate(z);
  }

 private:
  FirstOrderCoefficients c_{};
  double s_ = 0.0;
  double y_ = 0.0;
  std::uint64_t rejected_ = 0;
};

/// How a first-order continuous filter becomes discrete.
enum class FirstOrderMethod {
  /// Bilinear s = (2/Ts)(1 - z^-1)/(1 + z^-1): unit DC gain, a zero at Nyquist, the corner
  /// warped below its continuous value (noticeably so above a tenth of the sampling rate).
  kTustin,
  /// Bilinear with c = wc / tan(wc Ts / 2): the discrete response equals the continuous one
  /// exactly at the corner (|H| = 1/sqrt(2), -45 deg) and at DC.
  kTustinPrewarped,
  /// Exact zero-order hold: b0 = 0, b1 = 1 - p, a1 = -p with p = exp(-wc Ts). For an input held
  /// over each period the output equals the continuous filter's at every sampling instant, at
  /// the price of one sample of delay (the held input shows up one sample later).
  kZoh,
};

/// What the designed first-order filters below share: one section whose coefficients their
/// constructor computes once, stepped on the hot path, at the sampling period ts_s.
class DesignedFirstOrder {
 public:
  /// Real-time safe.
  double step(double x) noexcept { return section_.step(x); }
  /// Real-time safe: zero state.
  void reset() noexcept { section_.reset(); }
  /// Real-time safe: start from the steady state of a constant input x (no transient).
  void settle(double x) noexcept { section_.settle(x); }

  [[nodiscard]] double ts_s() const noexcept { return ts_s_; }
  [[nodiscard]] const FirstOrderCoefficients& coefficients() const noexcept {
    return section_.coefficients();
  }
  [[nodiscard]] double output() const noexcept { return section_.output(); }
  [[nodiscard]] std::uint64_t rejected() const noexcept { return section_.rejected(); }
  /// The implemented discrete response at z = e^{j omega Ts}.
  [[nodiscard]] std::complex<double> frequency_response(double omega_rad_s) const noexcept {
    return section_.evaluate(std::polar(1.0, omega_rad_s * ts_s_));
  }

 protected:
  /// The derived constructor checks ts_s and sets the section.
  explicit DesignedFirstOrder(double ts_s) noexcept : ts_s_(ts_s) {}
  FirstOrderSection section_;

 private:
  double ts_s_;
};

/// wc / (s + wc), unit DC gain, discretised by the chosen method.
class FirstOrderLowPass : public DesignedFirstOrder {
 public:
  /// corner_rad_s > 0 (and below pi / Ts for kTustinPrewarped), ts_s > 0; otherwise throws
  /// std::invalid_argument.
  FirstOrderLowPass(double corner_rad_s, double ts_s, FirstOrderMethod method);

  [[nodiscard]] double corner_rad_s() const noexcept { return corner_rad_s_; }
  [[nodiscard]] FirstOrderMethod method() const noexcept { return method_; }

 private:
  double corner_rad_s_;
  FirstOrderMethod method_;
};

/// (s/wz + 1) / (s/wp + 1): a lead for wz < wp, a lag for wz > wp; unit DC gain. Discretised by
/// Tustin prewarped at the centre frequency sqrt(wz wp), where the continuous lead-lag has its
/// largest phase shift: there the discrete response equals the continuous one exactly (gain
/// sqrt(wp / wz), phase asin((wp - wz) / (wp + wz))), and at DC.
class LeadLag : public DesignedFirstOrder {
 public:
  /// zero_rad_s > 0, pole_rad_s > 0, the centre below pi / Ts; otherwise throws
  /// std::invalid_argument.
  LeadLag(double zero_rad_s, double pole_rad_s, double ts_s);

  [[nodiscard]] double zero_rad_s() const noexcept { return zero_rad_s_; }
  [[nodiscard]] double pole_rad_s() const noexcept { return pole_rad_s_; }
  [[nodiscard]] double centre_rad_s() const noexcept {
    return std::sqrt(zero_rad_s_ * pole_rad_s_);
  }

 private:
  double zero_rad_s_;
  double pole_rad_s_;
};

}  // namespace ambd::control
