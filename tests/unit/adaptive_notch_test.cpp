// AdaptiveNotch against closed forms: the exact open-loop convergence of its discrete law, its
// notch depth at integer and non-integer samples per revolution, tracking through a speed ramp,
// its frequency response against paper A eqs (14)/(15), and the sign convention of its
// stability condition in a closed loop.
#include "control/controllers/adaptive_notch.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kTs = 1e-4;
constexpr cd kJ{0.0, 1.0};

double hz(double f) {
  return 2.0 * kPi * f;
}
double db(double ratio) {
  return 20.0 * std::log10(ratio);
}

// Complex amplitude of the tone e^{j w t} in s (t_k = k Ts), Hann-weighted so that other tones
// leak by far less than the levels measured here.
cd tone(const std::vector<cd>& s, double w_rad_s) {
  cd acc = 0.0;
  double wsum = 0.0;
  const double n = static_cast<double>(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double h = 0.5 - 0.5 * std::cos(2.0 * kPi * (static_cast<double>(k) + 0.5) / n);
    acc += h * s[k] * std::polar(1.0, -w_rad_s * static_cast<double>(k) * kTs);
    wsum += h;
  }
  return acc / wsum;
}

AdaptiveNotchParams params(double eps, double theta) {
  AdaptiveNotchParams p;
  p.dt_s = kTs;
  p.eps_rad_s = eps;
  p.theta_rad = theta;
  return p;
}

TEST(AdaptiveNotch, RejectsBadParameters) {
  EXPECT_THROW(AdaptiveNotch(params(-1.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(AdaptiveNotch(params(6000.0, 0.0)), std::invalid_argument);  // eps Ts > 0.5
  EXPECT_THROW(AdaptiveNotch(params(5.0, std::nan(""))), std::invalid_argument);
  AdaptiveNotchParams p = params(5.0, 0.0);
  p.dt_s = 0.0;
  EXPECT_THROW((AdaptiveNotch(p)), std::invalid_argument);
  AdaptiveNotch notch(params(5.0, 0.0));
  EXPECT_FALSE(notch.set_eps(-2.0));
  EXPECT_FALSE(notch.set_theta(INFINITY));
  EXPECT_DOUBLE_EQ(notch.params().eps_rad_s, 5.0);
}

// Open loop, pure synchronous input u = A e^{j(Omega t + phi)}: in the rotating frame the error
// obeys w_{k+1} - w* = (1 - kappa)(w_k - w*) with |1 - kappa| = e^{-eps cos(theta) Ts}, so the
// output's magnitude is A e^{-eps cos(theta) k Ts} at every sample: the continuous pole's decay,
// exactly. 230 Hz is 43.48 samples per revolution.
TEST(AdaptiveNotch, ConvergesExactlyAtTheContinuousRate) {
  const double omega = hz(230.0);
  const double a = 2e-5;
  const double phi0 = 0.7;
  for (const double theta : {0.0, 0.6, -1.1}) {
    const double eps = 5.0;
    AdaptiveNotch notch(params(eps, theta));
    double worst = 0.0;
    int first_below_60db = -1;
    const int n = 40000;
    for (int k = 0; k < n; ++k) {
      const cd u = std::polar(a, omega * k * kTs + phi0);
      const AdaptiveNotchOutput out = notch.step(u.real(), u.imag(), omega);
      const double expected = a * std::exp(-eps * std::cos(theta) * k * kTs);
      worst = std::max(worst, std::abs(std::hypot(out.e1, out.e2) - expected) / a);
      // The output is the input minus the estimate used.
      EXPECT_NEAR(out.e1 + out.x1, u.real(), 1e-18);
      if (first_below_60db < 0 && std::hypot(out.e1, out.e2) < 1e-3 * a) first_below_60db = k;
    }
    EXPECT_LT(worst, 1e-10) << "theta " << theta;
    // 60 dB after ln(1000) / (eps cos theta): 1.38 s for theta = 0.
    const double t60 = std::log(1000.0) / (eps * std::cos(theta));
    EXPECT_NEAR(first_below_60db * kTs, t60, 1.5 * kTs) << "theta " << theta;
    EXPECT_NEAR(notch.amplitude(), a, 1e-10 * a + a * std::exp(-eps * std::cos(theta) * n * kTs));
  }
}

// The estimate of a synchronous whirl plus a non-synchronous tone and a 3x harmonic (on u1 only,
// so each is half forward, half backward whirl): the synchronous part is removed by more than
// 60 dB in steady state, at integer (200 Hz: 50) and non-integer (230 Hz: 43.48; 233.3 Hz:
// 42.86) samples per revolution; the other tones pass with the response the discrete law
// predicts, which is within 1e-4 of the continuous one; the estimate holds the synchronous part.
TEST(AdaptiveNotch, NotchDepthAndOtherTonesInSteadyState) {
  const double a = 1e-5;
  const double b = 0.5 * a;   // 97 Hz tone
  const double b3 = 0.2 * a;  // 3x harmonic
  for (const double f : {200.0, 230.0, 233.3, 400.0}) {
    const double omega = hz(f);
    const double wt = hz(97.0);
    AdaptiveNotch notch(params(5.0, 0.0));
    const int n_total = 40000;  // 4 s = 20 time constants
    const int n_meas = 10000;   // the last 1 s
    std::vector<cd> out;
    out.reserve(n_meas);
    double worst_estimate_error = 0.0;
    for (int k = 0; k < n_total; ++k) {
      const double t = k * kTs;
      const cd sync = std::polar(a, omega * t + 0.3);
      const double u1 = sync.real() + b * std::cos(wt * t) + b3 * std::cos(3.0 * omega * t + 1.0);
      const AdaptiveNotchOutput o = notch.step(u1, sync.imag(), omega);
      if (k >= n_total - n_meas) {
        out.emplace_back(o.e1, o.e2);
        worst_estimate_error = std::max(worst_estimate_error, std::abs(cd(o.x1, o.x2) - sync) / a);
      }
    }
    const int k0 = n_total - n_meas;
    auto measured = [&](double w) { return tone(out, w) * std::polar(1.0, -w * k0 * kTs); };
    const double depth_db = db(std::abs(measured(omega)) / a);
    EXPECT_LT(depth_db, -60.0) << f << " Hz";
    RecordProperty("depth_db_" + std::to_string(static_cast<int>(f)), std::to_string(depth_db));
    struct Tone {
      double w, amp, phase;
    };
    const Tone others[] = {{wt, b, 0.0}, {3.0 * omega, b3, 1.0}};
    for (const Tone& o : others) {
      for (const double sign : {1.0, -1.0}) {
        const cd predicted =
            std::polar(0.5 * o.amp, sign * o.phase) * notch.output_response(omega, sign * o.w);
        EXPECT_LT(std::abs(measured(sign * o.w) - predicted), 1e-5 * o.amp)
            << f << " Hz, " << sign * o.w;
        // Discrete against continuous: O(eps Ts) apart away from the notch.
        const cd continuous = anf_continuous_output_response(5.0, 0.0, omega, sign * o.w);
        EXPECT_LT(std::abs(notch.output_response(omega, sign * o.w) - continuous), 5.0 * kTs);
        EXPECT_GT(std::abs(continuous), 0.99);  // the other tones pass
      }
    }
    // The estimate ripples by what of the other tones it takes in: |1 - H| at each.
    double ripple = 0.0;
    for (const Tone& o : others) {
      for (const double sign : {1.0, -1.0}) {
        ripple += 0.5 * o.amp * std::abs(1.0 - notch.output_response(omega, sign * o.w));
      }
    }
    EXPECT_LT(worst_estimate_error, ripple / a + 1e-6) << f << " Hz";
    EXPECT_GT(worst_estimate_error, 0.5 * ripple / a) << f << " Hz";
  }
}

// Speed ramp 100 -> 300 Hz in 2 s (alpha = 628 rad/s^2), measured speed given every sample. The
// rotation uses the speed at the start of each sample, so the input runs ahead by
// delta = alpha Ts^2 / 2 per sample and the relative error settles at
// |(1 - e^{-j delta}) / (1 - e^{-j delta} (1 - kappa))| ~ alpha Ts / (2 eps) = 0.63 % (-44 dB).
TEST(AdaptiveNotch, TracksASpeedRamp) {
  const double eps = 5.0;
  AdaptiveNotch notch(params(eps, 0.0));
  const double w0 = hz(100.0);
  const double alpha = hz(100.0);  // rad/s^2
  const double a = 1e-5;
  const int n_settle = 30000;
  const int n_ramp = 20000;
  double worst_late = 0.0;
  double best_late = 1.0;
  for (int k = 0; k < n_settle + n_ramp; ++k) {
    const double tr = std::max(0, k - n_settle) * kTs;  // time into the ramp
    const double t = k * kTs;
    const double phase = w0 * t + 0.5 * alpha * tr * tr;
    const double omega = w0 + alpha * tr;
    const cd u = std::polar(a, phase);
    const AdaptiveNotchOutput o = notch.step(u.real(), u.imag(), omega);
    if (k >= n_settle + 15000) {  // 1.5 s into the ramp: the onset transient is e^{-7.5}
      const double rel = std::abs(cd(o.x1, o.x2) - u) / a;
      worst_late = std::max(worst_late, rel);
      best_late = std::min(best_late, rel);
    }
  }
  const double delta = 0.5 * alpha * kTs * kTs;
  const cd lag = std::polar(1.0, -delta);
  const double predicted = std::abs((1.0 - lag) / (1.0 - lag * (1.0 - notch.correction_gain())));
  EXPECT_NEAR(predicted, alpha * kTs / (2.0 * eps), 1e-3 * predicted);
  EXPECT_NEAR(worst_late, predicted, 0.01 * predicted);
  EXPECT_NEAR(best_late, predicted, 0.01 * predicted);
  EXPECT_LT(worst_late, 0.01);  // still tracks: -40 dB
}

// The paper's eq (15) is this filter's x1/u1 under the quadrature of a forward whirl,
// u2 = -(s/Omega) u1: excite u1 = cos(w t), u2 = (w/Omega) sin(w t) and compare the x output's
// phasor with 1/(1 + G_ANF) of eq (14) at s = j w. Also: eqs (14) and (15) are consistent, the
// discrete law has its zero exactly at Omega, and a Tustin discretisation would not.
TEST(AdaptiveNotch, FrequencyResponseMatchesPaperEq14) {
  const double omega = hz(200.0);
  const double eps = 5.0;
  for (const double theta : {0.0, 0.7}) {
    AdaptiveNotch notch(params(eps, theta));
    for (const double ratio : {0.3, 0.9, 0.98, 0.995, 1.0, 1.005, 1.02, 1.1, 2.0, 3.0}) {
      const double w = ratio * omega;
      const cd s = kJ * w;
      const cd eq14_output = 1.0 / (1.0 + paper_a_eq14_g_anf(eps, theta, omega, s));
      EXPECT_LT(std::abs(1.0 - paper_a_eq15_x1_over_u1(eps, theta, omega, s) - eq14_output), 1e-12);
      // The discrete phasor of e1 for that two-input excitation: u = a+ e^{jwt} + a- e^{-jwt}.
      const double ap = 0.5 * (1.0 + ratio);
      const double am = 0.5 * (1.0 - ratio);
      const cd discrete =
          ap * notch.output_response(omega, w) + am * std::conj(notch.output_response(omega, -w));
      // Matched pole-zero against continuous: O(eps Ts) apart (Tustin: 0.31 at Omega, below).
      EXPECT_LT(std::abs(discrete - eq14_output), 2.0 * eps * kTs)
          << "theta " << theta << " w/Omega " << ratio;
      if (ratio == 1.0) {
        EXPECT_LT(std::abs(discrete), 1e-12);
      }
      if (ratio == 0.3 || ratio >= 2.0) {
        EXPECT_NEAR(std::abs(discrete), 1.0, 0.01);
      }

      // Simulated: 8 s (>= 30 open-loop time constants), phasor over the last 3 s.
      notch.reset();
      std::vector<cd> e1;
      const int n = 80000;
      for (int k = 0; k < n; ++k) {
        const double t = k * kTs;
        const AdaptiveNotchOutput o = notch.step(std::cos(w * t), ratio * std::sin(w * t), omega);
        if (k >= n - 30000) e1.emplace_back(o.e1, 0.0);
      }
      const cd sim = 2.0 * tone(e1, w) * std::polar(1.0, -w * (n - 30000) * kTs);
      EXPECT_LT(std::abs(sim - discrete), 2e-6) << "theta " << theta << " w/Omega " << ratio;
    }
  }
  // Tustin maps s = j (2/Ts) tan(w Ts / 2): its notch sits at w = (2/Ts) atan(Omega Ts / 2),
  // Omega^3 Ts^2 / 12 = 1.65 rad/s below Omega at 200 Hz; at Omega itself it leaves |H| ~ 1/3.
  const double warped = 2.0 / kTs * std::tan(0.5 * omega * kTs);
  EXPECT_NEAR(warped - omega, std::pow(omega, 3) * kTs * kTs / 12.0, 0.01 * (warped - omega));
  const double tustin_at_omega = std::abs(anf_continuous_output_response(eps, 0.0, omega, warped));
  EXPECT_GT(tustin_at_omega, 0.25);
  EXPECT_LT(db(tustin_at_omega), -8.0);
  AdaptiveNotch notch(params(eps, 0.0));
  EXPECT_LT(std::abs(notch.output_response(omega, omega)), 1e-12);
}

// Inline closed loop, per axis and isotropic (so it acts on u = x + j y as one complex signal):
// the sensed displacement is y = d + p with p_{k+1} = a p_k - g e_k, e the notch output (what
// the PID would see). Then e = S (d - z) with S(q) = (q - a) / (q - a + g). At 200 Hz,
// a = 0.95, g = 0.5: arg S = 58.4 deg, |S| = 0.238. This checks the sign convention: stable for
// |arg S + theta| < 90 deg (NOT the printed |arg S - theta| < 90 deg of eq (36)), at the
// first-order rate notch_convergence_rate_per_s().
struct LoopResult {
  double early_error = 0.0;  // |e| averaged over [0.5, 0.6] s
  double late_error = 0.0;   // over [1.5, 1.6] s
  double amplitude = 0.0;    // estimate amplitude at the end
};

LoopResult run_loop(AdaptiveNotch& notch, double omega, double a_dist, int steps) {
  const double a = 0.95;
  const double g = 0.5;
  cd p = 0.0;
  LoopResult r;
  for (int k = 0; k < steps; ++k) {
    const cd d = std::polar(a_dist, omega * k * kTs);
    const cd y = d + p;
    const AdaptiveNotchOutput o = notch.step(y.real(), y.imag(), omega);
    const cd e(o.e1, o.e2);
    p = a * p - g * e;
    if (k >= 5000 && k < 6000) r.early_error += std::abs(e) / 1000.0;
    if (k >= 15000 && k < 16000) r.late_error += std::abs(e) / 1000.0;
  }
  r.amplitude = notch.amplitude();
  return r;
}

TEST(AdaptiveNotch, ClosedLoopStabilityFollowsArgS1PlusTheta) {
  const double omega = hz(200.0);
  const cd q = std::polar(1.0, omega * kTs);
  const cd s1 = (q - 0.95) / (q - 0.95 + 0.5);
  EXPECT_NEAR(std::arg(s1) * 180.0 / kPi, 58.4, 0.1);
  const double opt = notch_optimal_theta_rad(s1);
  EXPECT_NEAR(opt, -std::arg(s1), 1e-15);
  const double eps = 50.0;  // fast enough to tell apart in 1.6 s
  const double a_dist = 1e-5;
  for (const double offset_deg : {0.0, 60.0, -60.0, 80.0, 100.0, -100.0, 120.0, 180.0}) {
    const double theta = opt + offset_deg * kPi / 180.0;
    AdaptiveNotch notch(params(eps, theta));
    const LoopResult r = run_loop(notch, omega, a_dist, 16000);
    const double margin = notch_phase_margin_rad(s1, theta);
    EXPECT_NEAR(margin, (90.0 - std::abs(offset_deg)) * kPi / 180.0, 1e-12);
    const double rate = notch_convergence_rate_per_s(notch.params(), s1);
    EXPECT_NEAR(rate, eps * std::abs(s1) * std::cos(offset_deg * kPi / 180.0), 0.02 * eps);
    // Measured rate of the error between 0.55 s and 1.55 s against the first-order one.
    const double measured = -std::log(r.late_error / r.early_error) / 1.0;
    EXPECT_NEAR(measured, rate, 0.03 * std::abs(rate) + 0.015 * eps * std::abs(s1))
        << offset_deg << " deg";
    if (margin > 0.0) {
      EXPECT_LT(r.late_error, r.early_error) << offset_deg << " deg";
    } else {
      EXPECT_GT(r.late_error, r.early_error) << offset_deg << " deg";
    }
  }
  // The printed eq (36) would pick theta = +arg S1 as the optimum: here that diverges.
  AdaptiveNotch printed(params(eps, std::arg(s1)));
  EXPECT_LT(notch_phase_margin_rad(s1, std::arg(s1)), 0.0);
  const LoopResult r = run_loop(printed, omega, a_dist, 16000);
  EXPECT_GT(r.amplitude, 100.0 * a_dist);
  // Converged at the optimum, the estimate is the disturbance and the PID sees none of it.
  AdaptiveNotch best(params(eps, opt));
  const LoopResult rb = run_loop(best, omega, a_dist, 16000);
  EXPECT_NEAR(rb.amplitude, a_dist, 1e-7 * a_dist);
  EXPECT_LT(rb.late_error, 1e-6 * a_dist);
}

TEST(AdaptiveNotch, ReverseWhirlWithNegativeSpeed) {
  // u1 = cos, u2 = -sin: the backward whirl, notched by passing -Omega; the +Omega notch leaves it.
  const double omega = hz(150.0);
  AdaptiveNotch forward(params(20.0, 0.0));
  AdaptiveNotch backward(params(20.0, 0.0));
  double e_fwd = 0.0;
  double e_bwd = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const cd u = std::polar(1.0, -omega * k * kTs);
    const AdaptiveNotchOutput of = forward.step(u.real(), u.imag(), omega);
    const AdaptiveNotchOutput ob = backward.step(u.real(), u.imag(), -omega);
    e_fwd = std::hypot(of.e1, of.e2);
    e_bwd = std::hypot(ob.e1, ob.e2);
  }
  EXPECT_LT(e_bwd, 1e-13);
  EXPECT_NEAR(e_fwd, std::abs(forward.output_response(omega, -omega)), 1e-3);
  EXPECT_GT(e_fwd, 0.99);
}

TEST(AdaptiveNotch, ThetaChangeAndResetAndNonFinite) {
  const double omega = hz(230.0);
  AdaptiveNotch notch(params(20.0, 0.0));
  for (int k = 0; k < 5000; ++k) {
    const cd u = std::polar(1.0, omega * k * kTs);
    notch.step(u.real(), u.imag(), omega);
  }
  const cd before = notch.estimate();
  EXPECT_TRUE(notch.set_theta(theta_from_paper_a_rad(-170.0 * kPi / 180.0)));
  EXPECT_NEAR(notch.params().theta_rad, 10.0 * kPi / 180.0 - 2.0 * kPi, 1e-12);
  EXPECT_EQ(notch.estimate(), before);  // bumpless
  EXPECT_TRUE(notch.set_eps(2.0));
  EXPECT_EQ(notch.estimate(), before);

  const AdaptiveNotchOutput held = notch.step(std::nan(""), 0.0, omega);
  EXPECT_EQ(notch.rejected(), 1u);
  EXPECT_EQ(held.e1, 0.0);
  EXPECT_EQ(held.e2, 0.0);
  EXPECT_EQ(cd(held.x1, held.x2), before);
  const AdaptiveNotchOutput no_speed = notch.step(0.0, 0.0, INFINITY);
  EXPECT_TRUE(std::isfinite(no_speed.e1) && std::isfinite(no_speed.x1));
  EXPECT_EQ(notch.estimate(), before);
  EXPECT_EQ(notch.rejected(), 2u);

  notch.reset();
  EXPECT_EQ(notch.amplitude(), 0.0);
  EXPECT_EQ(notch.phase_rad(), 0.0);
}

}  // namespace
}  // namespace ambd::control
