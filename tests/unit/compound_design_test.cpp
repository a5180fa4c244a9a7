// The shipped compound controller's repetitive-control design (config/controllers/
// compound_paper_a.json) against the sampled loop of model A: the small-gain condition
// |a_f + X(e^{j w Ts})| < 1 up to Nyquist, X = K_rc G_f Q e^{j w T1} S0
// (repetitive_controller.hpp), with S0 the plant from the RC's output to the measured current with
// the PID loop closed. The numbers recorded in the file's "derivation" are recomputed here.
#include <cmath>
#include <complex>
#include <numbers>

#include <gtest/gtest.h>

#include "control/controllers/compound_controller.hpp"
#include "control/design/loop_analysis.hpp"
#include "control/plant/point_mass_plant.hpp"
#include "daemon/config/controller_factory.hpp"
#include "daemon/config/json_reader.hpp"
#include "tests/repo_path.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;
constexpr int kDelay = 1;

std::unique_ptr<Controller> shipped(const char* file) {
  const config::JsonSource src = config::load_json_file(ambd::test::repo_path(file));
  config::ObjectReader r(src, src.root, "");
  auto c = config::make_controller(r, 2, kTs);
  r.finish();
  return c;
}

// S0(w) = P_i(z) / (1 + L(z)) for model A with k_x, k_i scaled: P_i the amplifier's ZOH lag
// with the computation delay, L the sampled PID loop.
class RcLoop {
 public:
  RcLoop(const CompoundController& c, double kx_scale, double ki_scale) : c_(c) {
    plant::PointMassParams p;
    p.k_x_N_m *= kx_scale;
    p.k_i_N_A *= ki_scale;
    const plant::PointMassPlant plant(p, 1);
    const Pid& pid = c.pid().axis(0);
    loop_ = std::make_unique<SampledAxisLoop>(
        plant.linearised(0.0), 0, [&pid](double w) { return pid.frequency_response(w); }, kTs,
        kDelay);
    pole_ = std::exp(-kTs / p.amplifier.time_constant_s);
  }
  [[nodiscard]] std::complex<double> s0(double w) const {
    const std::complex<double> q = std::polar(1.0, -w * kTs);  // z^-1
    const std::complex<double> amplifier = (1.0 - pole_) * q / (1.0 - pole_ * q);
    return amplifier * std::pow(q, kDelay) / (1.0 + (*loop_)(w));
  }
  [[nodiscard]] std::complex<double> x(double w, double gain_scale) const {
    return gain_scale * c_.rc(0).compensator_response(w) * s0(w);
  }
  // max over w up to Nyquist of |c(w) + X|, the memory's coefficient c = a_f except in its DC
  // tooth (w < Omega / 2), where the angular mean of the last revolution is removed: there a
  // content at w keeps the fraction 1 - sinc(w / Omega) of itself (repetitive_controller.hpp).
  // Between harmonics above Omega / 2 the same removal only lowers c; using a_f is conservative.
  [[nodiscard]] double worst(double gain_scale, double speed_hz, double* at_rad_s = nullptr) const {
    const double af = c_.rc(0).params().forgetting;
    const double omega = 2.0 * std::numbers::pi * speed_hz;
    double worst = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const double w = std::numbers::pi / kTs * (i + 0.5) / n;
      const double r = w / omega;
      const double c =
          r < 0.5 ? af * (1.0 - std::sin(std::numbers::pi * r) / (std::numbers::pi * r)) : af;
      const double v = std::abs(c + x(w, gain_scale));
      if (v > worst) {
        worst = v;
        if (at_rad_s != nullptr) *at_rad_s = w;
      }
    }
    return worst;
  }
  // 1/e time of harmonic w from the per-revolution contraction.
  [[nodiscard]] double tau_s(double w, double speed_hz) const {
    return 1.0 / (speed_hz * -std::log(c_.rc(0).contraction(w, s0(w))));
  }

 private:
  const CompoundController& c_;
  std::unique_ptr<SampledAxisLoop> loop_;
  double pole_ = 0.0;
};

const CompoundController& as_compound(const std::unique_ptr<Controller>& c) {
  const auto* cc = dynamic_cast<const CompoundController*>(c.get());
  EXPECT_NE(cc, nullptr);
  return *cc;
}

TEST(CompoundDesign, ShippedRcIsInsideTheSmallGainBoundWithMarginTwo) {
  const auto c = shipped("config/controllers/compound_paper_a.json");
  const RcLoop loop(as_compound(c), 1.0, 1.0);
  for (double speed : {200.0, 250.0}) {
    SCOPED_TRACE(speed);
    EXPECT_LT(loop.worst(1.0, speed), 1.0);
    EXPECT_LT(loop.worst(1.9, speed), 1.0);
    // The bound the file records, 0.0202 A/A, is twice the gain: beyond it the loop fails,
    // near 1.1 kHz, where the phase of X comes closest to 90 deg.
    double at = 0.0;
    EXPECT_GT(loop.worst(2.1, speed, &at), 1.0);
    EXPECT_GT(at, 2.0 * std::numbers::pi * 800.0);
    EXPECT_LT(at, 2.0 * std::numbers::pi * 1500.0);
  }
}

TEST(CompoundDesign, ShippedRcStaysStableWithTheStiffnessesTwentyPercentOff) {
  const auto c = shipped("config/controllers/compound_paper_a.json");
  for (double kx : {0.8, 1.0, 1.2}) {
    for (double ki : {0.8, 1.0, 1.2}) {
      SCOPED_TRACE(testing::Message() << "k_x x " << kx << ", k_i x " << ki);
      const RcLoop loop(as_compound(c), kx, ki);
      EXPECT_LT(loop.worst(1.0, 200.0), 1.0);
      EXPECT_LT(loop.worst(1.0, 250.0), 1.0);
    }
  }
}

TEST(CompoundDesign, RecordedHarmonicTimeConstants) {
  const auto c = shipped("config/controllers/compound_paper_a.json");
  const RcLoop loop(as_compound(c), 1.0, 1.0);
  // derivation.repetitive: 0.042 / 0.022 / 0.019 s at 200 Hz, 0.022 / 0.018 / 0.011 s at 250 Hz.
  const double expected[2][3] = {{0.042, 0.022, 0.019}, {0.022, 0.018, 0.011}};
  const double speeds[2] = {200.0, 250.0};
  for (int s = 0; s < 2; ++s) {
    for (int k = 0; k < 3; ++k) {
      const double w = 2.0 * std::numbers::pi * speeds[s] * (2 * k + 1);
      EXPECT_NEAR(loop.tau_s(w, speeds[s]), expected[s][k], 0.0015)
          << speeds[s] << " Hz, order " << 2 * k + 1;
    }
  }
}

TEST(CompoundDesign, PaperGainsAreStableButSlowAtFiveX) {
  // REPORT.md A3: the paper's RC (K 0.00174 A/A, N1 4, first-order Q at 1e4 rad/s) has
  // tau 0.26 / 0.24 / 0.66 s at 200 Hz and its 5x phase is 97 deg, next to the 90 deg limit.
  const auto c = shipped("config/controllers/compound_paper_a_paper_gains.json");
  const RcLoop loop(as_compound(c), 1.0, 1.0);
  EXPECT_LT(loop.worst(1.0, 200.0), 1.0);
  const double w5 = 2.0 * std::numbers::pi * 1000.0;
  const std::complex<double> x5 = loop.x(w5, 1.0);
  EXPECT_NEAR(std::fmod(std::arg(x5) * 180.0 / std::numbers::pi + 360.0, 360.0), 97.3, 0.5);
  // The model check's 0.66 s is for a_f = 1; the file's a_f = 0.999 shortens it to 0.61 s.
  EXPECT_GT(loop.tau_s(w5, 200.0), 0.55);
  EXPECT_LT(loop.tau_s(w5, 200.0), 0.66);
}

// Why the RC alone lags a ramp at low speed: below the PID's crossover S0 is small (the PID
// fights the current the RC injects) and G_f's lead has little gain, so |X| at 3x of 55 Hz is a
// sixth of that at 200 Hz; with a quarter of the revolutions per second its 1/e time is 0.24 s
// against 0.022 s. On a 20 Hz/s ramp a target that moves with speed (the PID's response to an
// uncalibrated runout harmonic, C(j k Omega) r_k) is then held only 21 dB below PID only at 55 Hz
// (docs/results/paper_a.md, ramp section); the runout table removes that target.
TEST(CompoundDesign, LowHarmonicsAtLowSpeedLearnAnOrderOfMagnitudeSlower) {
  const auto c = shipped("config/controllers/compound_paper_a.json");
  const RcLoop loop(as_compound(c), 1.0, 1.0);
  const double w3_55 = 2.0 * std::numbers::pi * 55.0 * 3;
  const double w3_200 = 2.0 * std::numbers::pi * 200.0 * 3;
  const double w5_55 = 2.0 * std::numbers::pi * 55.0 * 5;
  EXPECT_NEAR(loop.tau_s(w3_55, 55.0), 0.242, 0.005);
  EXPECT_NEAR(loop.tau_s(w5_55, 55.0), 0.090, 0.005);
  EXPECT_GT(loop.tau_s(w3_55, 55.0), 10.0 * loop.tau_s(w3_200, 200.0));
  EXPECT_LT(std::abs(loop.x(w3_55, 1.0)), std::abs(loop.x(w3_200, 1.0)) / 6.0);
}

// config/controllers/compound_paper_a_rc_boost.json: the RC with the low-frequency shelf
// B = (s + 2250)/(s + 1000). B's lag near 1 kHz lowers the small-gain bound from 0.0202 to
// 0.0142 A/A; the file's gain 0.0071 A/A is again half of it, at every speed (the DC tooth's
// coefficient depends on the speed, and B raises X below the fundamental as well).
TEST(CompoundDesign, BoostedRcIsInsideTheSmallGainBoundWithMarginTwo) {
  const auto c = shipped("config/controllers/compound_paper_a_rc_boost.json");
  const CompoundController& cc = as_compound(c);
  EXPECT_NE(cc.rc(0).params().low_boost, 1.0);
  const RcLoop loop(cc, 1.0, 1.0);
  for (double speed : {10.0, 50.0, 200.0, 300.0}) {
    SCOPED_TRACE(speed);
    EXPECT_LT(loop.worst(1.0, speed), 1.0);
    EXPECT_LT(loop.worst(1.95, speed), 1.0);
    double at = 0.0;
    EXPECT_GT(loop.worst(2.05, speed, &at), 1.0);
    // Lower than without the shelf (1.1 kHz): B's lag turns X towards 90 deg there.
    EXPECT_GT(at, 2.0 * std::numbers::pi * 600.0);
    EXPECT_LT(at, 2.0 * std::numbers::pi * 1000.0);
  }
}

TEST(CompoundDesign, BoostedRcStaysStableWithTheStiffnessesTwentyPercentOff) {
  const auto c = shipped("config/controllers/compound_paper_a_rc_boost.json");
  for (double kx : {0.8, 1.0, 1.2}) {
    for (double ki : {0.8, 1.0, 1.2}) {
      SCOPED_TRACE(testing::Message() << "k_x x " << kx << ", k_i x " << ki);
      const RcLoop loop(as_compound(c), kx, ki);
      EXPECT_LT(loop.worst(1.0, 50.0), 1.0);
      EXPECT_LT(loop.worst(1.0, 200.0), 1.0);
    }
  }
}

// What the shelf buys at low speed and costs at high speed, per harmonic. At 3x of 55 Hz the loop
// gain |X| is 1.2 times that without it (B = 1.72 there, K 0.70 times) and the 1/e time 0.20 s
// instead of 0.24 s; 5x of 55 Hz sits above w_b, where B's lag turns X away from 180 deg (0.13 s
// instead of 0.09 s). At 200 Hz 3x and 5x learn 2.7 / 1.9 times slower (0.058 / 0.036 s). Causal
// shaping cannot do much better with margin two (Bode: a gain step below 1 kHz costs phase at
// 1 kHz, where the bound is set); on the ramp the shelf still raises the least 3x reduction from
// 21 to 29 dB (tests/integration/compound_ramp_cli_test.cpp).
TEST(CompoundDesign, BoostedRcHasMoreLoopGainAtLowHarmonicsOfLowSpeed) {
  const auto plain_c = shipped("config/controllers/compound_paper_a.json");
  const auto boost_c = shipped("config/controllers/compound_paper_a_rc_boost.json");
  const RcLoop plain(as_compound(plain_c), 1.0, 1.0);
  const RcLoop boost(as_compound(boost_c), 1.0, 1.0);
  const double two_pi = 2.0 * std::numbers::pi;
  const double w3_55 = two_pi * 55.0 * 3;
  const double w5_55 = two_pi * 55.0 * 5;
  EXPECT_GT(std::abs(boost.x(w3_55, 1.0)), 1.15 * std::abs(plain.x(w3_55, 1.0)));
  EXPECT_NEAR(boost.tau_s(w3_55, 55.0), 0.201, 0.005);
  EXPECT_LT(boost.tau_s(w3_55, 55.0), plain.tau_s(w3_55, 55.0) / 1.15);
  EXPECT_NEAR(boost.tau_s(w5_55, 55.0), 0.126, 0.005);
  // 1x of 50 Hz: B = 2.2, the RC's 1x model (with the notch) is 1.5 times stronger.
  EXPECT_GT(std::abs(boost.x(two_pi * 50.0, 1.0)), 1.45 * std::abs(plain.x(two_pi * 50.0, 1.0)));
  const double expected_200[3] = {0.041, 0.058, 0.036};
  for (int k = 0; k < 3; ++k) {
    const double w = two_pi * 200.0 * (2 * k + 1);
    EXPECT_NEAR(boost.tau_s(w, 200.0), expected_200[k], 0.002) << "order " << 2 * k + 1;
  }
}

}  // namespace
}  // namespace ambd::control
