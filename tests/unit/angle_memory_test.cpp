// AngleMemory as the repetitive controller's internal model, against closed forms: the
// per-revolution gain G_h of its interpolation (Lagrange over WriteTaps samples, then cubic over
// bins, each averaged over where the bins fall), the steady-state gain 1/|1 - a_f G_h
// e^{-j 2 pi h}| at harmonics and between them, and that one revolution ago means one
// revolution ago at any speed.
#include "control/controllers/angle_memory.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kTs = 1e-4;

double hz(double f) {
  return 2.0 * kPi * f;
}

// Lagrange interpolation over nodes -(taps/2 - 1) .. taps/2 (unit spacing) of e^{j w t},
// evaluated at mu in (0, 1), divided by e^{j w mu}.
cd lagrange_gain(double w_per_node, int taps, double mu) {
  cd v = 0.0;
  for (int m = 1 - taps / 2; m <= taps / 2; ++m) {
    double l = 1.0;
    for (int q = 1 - taps / 2; q <= taps / 2; ++q) {
      if (q != m) l *= (mu - q) / static_cast<double>(m - q);
    }
    v += l * std::polar(1.0, w_per_node * m);
  }
  return v * std::polar(1.0, -w_per_node * mu);
}

cd mean_gain(double w_per_node, int taps) {
  cd acc = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) acc += lagrange_gain(w_per_node, taps, (i + 0.5) / n);
  return acc / static_cast<double>(n);
}

double max_error(double w_per_node, int taps) {
  double worst = 0.0;
  for (int i = 0; i <= 400; ++i) {
    worst = std::max(worst, std::abs(lagrange_gain(w_per_node, taps, i / 400.0) - 1.0));
  }
  return worst;
}

// Where "one revolution back" falls between stored samples at constant speed: the same fraction
// mu* = ceil(N) - N for every sample, N the samples per revolution (0 or 1: on a sample).
double mu_star(double omega) {
  const double n = 2.0 * kPi / (omega * kTs);
  return std::ceil(n) - n;
}

// One pass through the memory at harmonic h (h may be fractional): write over samples at mu*,
// read over bins (averaged: the read position moves across the bins from sample to sample).
template <std::size_t NBins, std::size_t Taps>
cd pass_gain(double h, double omega) {
  return lagrange_gain(h * omega * kTs, static_cast<int>(Taps), mu_star(omega)) *
         mean_gain(h * 2.0 * kPi / static_cast<double>(NBins), 4);
}

// A test waveform of the rotor angle: 1x, 3x, 5x.
struct Harmonic {
  double order, amp, phase;
};
const std::vector<Harmonic> kShape = {{1, 1.0, 0.2}, {3, 0.3, -1.0}, {5, 0.1, 0.5}};

double shape(double angle) {
  double v = 0.0;
  for (const Harmonic& h : kShape) v += h.amp * std::cos(h.order * angle + h.phase);
  return v;
}

// Worst-case interpolation error of the shape at this speed (write over samples, read over
// bins), from the Lagrange error bound of each harmonic.
template <std::size_t NBins, std::size_t Taps>
double shape_error_bound(double omega) {
  double e = 0.0;
  for (const Harmonic& h : kShape) {
    e += h.amp * (max_error(h.order * omega * kTs, static_cast<int>(Taps)) +
                  max_error(h.order * 2.0 * kPi / static_cast<double>(NBins), 4));
  }
  return e;
}

// Hann-weighted amplitude of cos(w t + .) in the real signal y (t_k = k Ts).
double amplitude(const std::vector<double>& y, double w) {
  cd acc = 0.0;
  double wsum = 0.0;
  const double n = static_cast<double>(y.size());
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double h = 0.5 - 0.5 * std::cos(2.0 * kPi * (static_cast<double>(k) + 0.5) / n);
    acc += h * y[k] * std::polar(1.0, -w * static_cast<double>(k) * kTs);
    wsum += h;
  }
  return 2.0 * std::abs(acc) / wsum;
}

TEST(AngleMemory, RejectsBadForgetting) {
  EXPECT_THROW(AngleMemory<>(1.5), std::invalid_argument);
  EXPECT_THROW(AngleMemory<>(std::nan("")), std::invalid_argument);
  AngleMemory<> m;
  EXPECT_DOUBLE_EQ(m.forgetting(), 0.999);
  EXPECT_FALSE(m.set_forgetting(-0.1));
  EXPECT_TRUE(m.set_forgetting(1.0));
  EXPECT_EQ(AngleMemory<>::bins(), 256u);
  EXPECT_EQ(m.previous(0.0), 0.0);
}

// The closed forms behind the header's table (230 Hz, 10 kHz, a_f = 0.999, 5x).
TEST(AngleMemory, InterpolationLossTable) {
  const double omega = hz(230.0);
  EXPECT_NEAR(mu_star(omega), 0.5217, 1e-4);
  EXPECT_NEAR(1.0 - std::abs(pass_gain<256, 2>(5.0, omega)), 6.44e-2, 0.01e-2);
  EXPECT_NEAR(1.0 - std::abs(pass_gain<256, 4>(5.0, omega)), 6.10e-3, 0.01e-3);
  EXPECT_NEAR(1.0 - std::abs(pass_gain<256, 6>(5.0, omega)), 6.40e-4, 0.05e-4);
  EXPECT_NEAR(1.0 - std::abs(pass_gain<256, 8>(5.0, omega)), 7.0e-5, 0.5e-5);
  EXPECT_LT(std::abs(std::arg(pass_gain<256, 8>(5.0, omega))), 1e-4);
  const cd write_only = lagrange_gain(5.0 * omega * kTs, 8, mu_star(omega));
  EXPECT_NEAR(1.0 / std::abs(1.0 - 0.999 * write_only), 935.0, 1.0);
  EXPECT_NEAR(1.0 / std::abs(1.0 - 0.999 * pass_gain<256, 8>(5.0, omega)), 931.5, 1.0);
  EXPECT_NEAR(1.0 / std::abs(1.0 - 0.999 * pass_gain<256, 2>(1.0, omega)), 278.0, 1.0);
  // Lagrange in its central interval never amplifies: the recursion is stable at every
  // frequency for a_f <= 1.
  for (double w = 0.01; w < kPi; w += 0.01) {
    for (double mu = 0.0; mu <= 1.0; mu += 0.05) {
      EXPECT_LE(std::abs(lagrange_gain(w, 8, mu)), 1.0 + 1e-12) << w << " " << mu;
    }
  }
}

// Write the shape for two revolutions, then another waveform: while the third revolution is
// written, previous(0) and previous(lead) return the shape one revolution back (the two-deep
// bins), and at() then holds the new waveform. At 20 Hz (500 samples, ~2 per bin: the read
// stencil overlaps freshly written bins), 230 Hz (43.48) and 400 Hz (25).
template <std::size_t NBins, std::size_t Taps>
void check_one_revolution_back(double f_hz) {
  const double omega = hz(f_hz);
  AngleMemory<NBins, Taps> m(1.0);
  const double theta0 = 0.3;
  const double lead = 4.0 * omega * kTs;  // N1 = 4
  const double tol = 1.2 * shape_error_bound<NBins, Taps>(omega) + 1e-9;
  double worst0 = 0.0;
  double worst_lead = 0.0;
  const int per_rev = static_cast<int>(std::ceil(2.0 * kPi / (omega * kTs)));
  for (int k = 0; k < 3 * per_rev; ++k) {
    const double theta = theta0 + omega * k * kTs;
    const int rev = static_cast<int>(std::floor(theta / (2.0 * kPi)));
    const double value = rev < 2 ? shape(theta) : -0.5 * std::sin(2.0 * theta) + 0.2;
    m.write(theta, value);
    // The switch of waveform at 4 pi is a jump: the Taps samples around it are interpolated
    // across it, so stay that far from it (one revolution back).
    const double guard = static_cast<double>(Taps) * omega * kTs;
    if (rev == 2 && theta + lead < 6.0 * kPi - guard) {
      worst0 = std::max(worst0, std::abs(m.previous(0.0) - shape(theta)));
      worst_lead = std::max(worst_lead, std::abs(m.previous(lead) - shape(theta + lead)));
    }
  }
  EXPECT_LT(worst0, tol) << f_hz << " Hz";
  EXPECT_LT(worst_lead, tol) << f_hz << " Hz";
  // Behind the write head the bins now hold the third revolution's waveform.
  const double end = theta0 + omega * (3 * per_rev - 1) * kTs;
  const double tol2 = 1.2 * 0.5 *
                          (max_error(2.0 * omega * kTs, static_cast<int>(Taps)) +
                           max_error(2.0 * 2.0 * kPi / static_cast<double>(NBins), 4)) +
                      1e-9;
  for (double back = 1.0; back < 5.5; back += 0.25) {  // the bins lag by Taps/2 - 1 samples
    const double a = end - back;
    if (a < 4.0 * kPi + static_cast<double>(Taps) * omega * kTs) continue;
    EXPECT_NEAR(m.at(a), -0.5 * std::sin(2.0 * a) + 0.2, tol2) << f_hz << " Hz, " << a;
  }
}

TEST(AngleMemory, ReadsOneRevolutionBack) {
  for (const double f : {20.0, 230.0, 400.0}) {
    check_one_revolution_back<256, 8>(f);
    check_one_revolution_back<256, 4>(f);
    check_one_revolution_back<200, 8>(f);  // not a power of two: the other index arithmetic
  }
}

// The internal model v_k = a_f v(theta_k - 2 pi) + e_k with e = harmonics + a tone at 3.7x:
// the steady-state gain at each is 1 / |1 - a_f G e^{-j 2 pi h}|, G the per-pass interpolation
// gain. The harmonics are amplified to ~1/(1 - a_f) (less the interpolation loss), the tone is
// not (~0.5 here). At an integer number of samples per revolution the write interpolation is
// exact (mu* = 0: a stored waveform recirculates with a per-revolution gain within 1e-13 of 1),
// but the sample-to-bin pattern then repeats every revolution and couples harmonics into each
// other by a few 1e-6 per pass, which the 1000x gain makes visible: only bounds are checked.
template <std::size_t Taps>
std::vector<double> internal_model_gains(double f_hz, double forgetting, int revolutions,
                                         double tone_order) {
  const double omega = hz(f_hz);
  AngleMemory<256, Taps> m(forgetting);
  const double samples_per_rev = 2.0 * kPi / (omega * kTs);
  const int n = static_cast<int>(revolutions * samples_per_rev);
  const int n_meas = static_cast<int>(200 * samples_per_rev);
  std::vector<double> y;
  y.reserve(n_meas);
  for (int k = 0; k < n; ++k) {
    const double theta = omega * k * kTs;
    double e = 0.0;
    for (const Harmonic& h : kShape) e += 1e-3 * std::cos(h.order * theta + h.phase);
    e += 1e-3 * std::cos(tone_order * theta);
    const double v = m.accumulate(theta, e);
    if (k >= n - n_meas) y.push_back(v);
  }
  std::vector<double> gains;
  for (const Harmonic& h : kShape) gains.push_back(amplitude(y, h.order * omega) / 1e-3);
  gains.push_back(amplitude(y, tone_order * omega) / 1e-3);
  return gains;
}

template <std::size_t Taps>
void check_internal_model(double f_hz, double forgetting, int revolutions) {
  const double omega = hz(f_hz);
  const double tone_order = 3.7;
  const std::vector<double> g =
      internal_model_gains<Taps>(f_hz, forgetting, revolutions, tone_order);
  for (std::size_t i = 0; i < kShape.size(); ++i) {
    const double predicted =
        1.0 / std::abs(1.0 - forgetting * pass_gain<256, Taps>(kShape[i].order, omega));
    EXPECT_NEAR(g[i], predicted, 0.02 * predicted)
        << f_hz << " Hz, " << kShape[i].order << "x, taps " << Taps;
  }
  const double tone_predicted =
      1.0 / std::abs(1.0 - forgetting * pass_gain<256, Taps>(tone_order, omega) *
                               std::polar(1.0, -2.0 * kPi * tone_order));
  EXPECT_NEAR(g.back(), tone_predicted, 0.02 * tone_predicted) << f_hz << " Hz";
  EXPECT_LT(g.back(), 1.0);
}

TEST(AngleMemory, InternalModelAtNonIntegerSamplesPerRevolution) {
  // 230 Hz = 43.48 samples per revolution, a_f = 0.999: 8000 revolutions settle to e^{-8}.
  check_internal_model<8>(230.0, 0.999, 8000);  // 1000 / 999 / 935 at 1x / 3x / 5x
  check_internal_model<2>(230.0, 0.999, 8000);  // linear: 278 / 41 / 15, as predicted
  // 23.3 Hz = 429.2 samples per revolution, 1.7 per bin: the read stencil overlaps bins written
  // in this revolution (the two-deep bins serve the old values).
  check_internal_model<8>(23.3, 0.99, 1000);
}

TEST(AngleMemory, InternalModelAtIntegerSamplesPerRevolution) {
  for (const double f : {200.0, 20.0}) {  // 50 and 500 samples per revolution
    const double forgetting = f > 100.0 ? 0.999 : 0.99;
    const std::vector<double> g =
        internal_model_gains<8>(f, forgetting, f > 100.0 ? 8000 : 1000, 3.7);
    for (std::size_t i = 0; i < kShape.size(); ++i) {
      EXPECT_GT(g[i], 0.9 / (1.0 - forgetting)) << f << " Hz, " << kShape[i].order << "x";
      EXPECT_LT(g[i], 1.01 / (1.0 - forgetting)) << f << " Hz, " << kShape[i].order << "x";
    }
    EXPECT_LT(g.back(), 1.0);
  }
}

// A learnt waveform survives speed jumps without any resampling: after two revolutions of the
// shape at 230 Hz, recirculate it (a_f = 1, no input) for 50 revolutions at 150 Hz, then 50 at
// 400 Hz: it loses only the per-pass interpolation loss, 1 - G_h, per revolution.
TEST(AngleMemory, WaveformSurvivesSpeedJumps) {
  AngleMemory<> m(1.0);
  double theta = 0.0;
  const double w230 = hz(230.0);
  while (theta < 4.0 * kPi) {
    m.write(theta, shape(theta));
    theta += w230 * kTs;
  }
  for (const double f : {150.0, 400.0}) {
    const double omega = hz(f);
    // Worst case per revolution: the interpolators' largest error at any fraction.
    const double loss_per_rev = shape_error_bound<256, 8>(omega);
    const double tol =
        1.2 * (100.0 * loss_per_rev + shape_error_bound<256, 8>(std::max(omega, w230))) + 1e-9;
    const double stop = theta + 50.0 * 2.0 * kPi;
    double worst = 0.0;
    for (; theta < stop; theta += omega * kTs) {
      const double v = m.accumulate(theta, 0.0);
      worst = std::max(worst, std::abs(v - shape(theta)));
    }
    EXPECT_LT(worst, tol) << f << " Hz";
    EXPECT_LT(worst, 0.05) << f << " Hz";
  }
  EXPECT_EQ(m.held(), 0u);
}

TEST(AngleMemory, HoldsWhenTheAngleDoesNotAdvanceAndResyncs) {
  AngleMemory<> m(1.0);
  const double omega = hz(230.0);
  double theta = 0.0;
  for (int k = 0; k < 200; ++k, theta += omega * kTs) m.write(theta, shape(theta));
  const double last = theta - omega * kTs;
  std::vector<double> before;
  for (int i = 0; i < 64; ++i) before.push_back(m.at(i * 0.1));
  m.write(last, 5.0);         // standstill
  m.write(last - 0.01, 5.0);  // backwards
  m.write(last + 3.5, 5.0);   // more than half a revolution: cannot be unwrapped
  EXPECT_EQ(m.held(), 3u);
  const double before_prev = m.previous(0.0);
  EXPECT_EQ(m.accumulate(last, 0.25), m.forgetting() * before_prev + 0.25);  // held, not stored
  EXPECT_EQ(m.held(), 4u);
  for (int i = 0; i < 64; ++i) EXPECT_EQ(m.at(i * 0.1), before[i]);

  // An angle discontinuity: resync, then continue from 2 rad further on. The bins skipped keep
  // what they had; the new ones follow the new samples.
  m.resync();
  const double jump_to = last + 2.0;
  for (int k = 0; k < 20; ++k) m.write(jump_to + k * omega * kTs, 0.0);  // 2.9 rad of zeros
  const double tol = 1.2 * shape_error_bound<256, 8>(omega);
  for (double a = last + 0.3; a < last + 1.7; a += 0.1) {
    EXPECT_NEAR(m.at(a), shape(a), tol) << a;  // skipped: still the shape written before
  }
  for (double a = jump_to + 0.2; a < jump_to + 2.0; a += 0.1) EXPECT_EQ(m.at(a), 0.0) << a;
}

TEST(AngleMemory, RejectsNonFiniteAndResets) {
  AngleMemory<64> m(0.9);
  double theta = 0.0;
  double out = 0.0;
  for (int k = 0; k < 100; ++k, theta += 0.05) out = m.accumulate(theta, 1.0);
  EXPECT_EQ(m.accumulate(std::nan(""), 1.0), out);
  EXPECT_EQ(m.accumulate(theta, INFINITY), out);
  EXPECT_EQ(m.rejected(), 2u);
  m.write(theta, std::nan(""));
  EXPECT_EQ(m.rejected(), 3u);
  EXPECT_TRUE(std::isfinite(m.previous(std::nan(""))));
  m.reset();
  for (int i = 0; i < 64; ++i) EXPECT_EQ(m.at(i * 0.1), 0.0);
  EXPECT_EQ(m.previous(0.0), 0.0);
}

// The write weights are cached across memories that store at the same angles (the axes of one
// controller): a memory's bins must be the same bit for bit whether it runs alone or between
// others at the same angles (cache hits) and at other angles (misses), through a speed change
// and a resync.
TEST(AngleMemory, SharedWriteWeightsChangeNothing) {
  using Memory = AngleMemory<256, 8>;
  auto angle_at = [](int k, double offset) {
    const double f_hz = k < 3000 ? 230.0 : 97.0;
    return std::fmod(offset + 2.0 * kPi * f_hz * k * kTs, 2.0 * kPi);
  };
  auto input_at = [](int k) { return std::sin(0.013 * k) + 0.3 * std::cos(0.071 * k); };
  // The reference on a thread of its own: its own cache, no other memory near it.
  Memory alone;
  std::thread([&] {
    for (int k = 0; k < 6000; ++k) {
      if (k == 4000) alone.resync();
      (void)alone.accumulate(angle_at(k, 0.0), input_at(k));
    }
  }).join();
  Memory same_angles_first, shared, other_angles;
  for (int k = 0; k < 6000; ++k) {
    if (k == 4000) {
      same_angles_first.resync();
      shared.resync();
    }
    // In odd periods (the first write among them) the memory at other angles writes just
    // before: the cache must miss.
    if (k % 2 == 0) {
      (void)same_angles_first.accumulate(angle_at(k, 0.0), 2.0 * input_at(k + 7));
    } else {
      (void)other_angles.accumulate(angle_at(k, 1.234), input_at(k));
    }
    (void)shared.accumulate(angle_at(k, 0.0), input_at(k));
    if (k % 2 == 0) {
      (void)other_angles.accumulate(angle_at(k, 1.234), input_at(k));
    } else {
      (void)same_angles_first.accumulate(angle_at(k, 0.0), 2.0 * input_at(k + 7));
    }
  }
  for (int b = 0; b < 1024; ++b) {
    const double phi = 2.0 * kPi * b / 1024.0;
    ASSERT_EQ(shared.at(phi), alone.at(phi)) << b;
  }
  EXPECT_EQ(shared.previous(0.1), alone.previous(0.1));
}

}  // namespace
}  // namespace ambd::control
