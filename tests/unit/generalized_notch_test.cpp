// Herzog's generalized notch filter: convergence of every order's coefficient on analytic loops
// (SISO per axis and a coupled two-axis loop), the convergence rate eps_h and its phase-error
// dependence, the speed table, the sampled-loop design against the single-axis loop analysis,
// the controller built from the shipped config, no allocation per step, and NaN inputs.
#include <array>
#include <cmath>
#include <complex>
#include <deque>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control/controllers/generalized_notch.hpp"
#include "control/controllers/generalized_notch_controller.hpp"
#include "control/controllers/pid_controller.hpp"
#include "control/design/generalized_notch_design.hpp"
#include "control/design/loop_analysis.hpp"
#include "control/plant/point_mass_plant.hpp"
#include "daemon/config/controller_factory.hpp"
#include "daemon/config/json_reader.hpp"
#include "tests/repo_path.hpp"

namespace ambd::control {
namespace {

using cd = std::complex<double>;
constexpr double kTs = 1e-4;
constexpr double kPi = std::numbers::pi;

// An analytic loop: e_k = sum_j A_j u_{k-j} (j = 1, 2; A_j real axes x axes matrices) plus a
// disturbance with a phasor D_{h,a} at every order. G_h = A_1 q + A_2 q^2, q = e^{-j h Omega Ts}.
struct FirLoop {
  std::size_t axes = 2;
  double a1[2][2] = {{0.8, 0.0}, {0.0, 0.8}};
  double a2[2][2] = {{-0.3, 0.0}, {0.0, -0.3}};

  [[nodiscard]] cd g(std::size_t r, std::size_t c, double w) const {
    const cd q = std::polar(1.0, -w * kTs);
    return a1[r][c] * q + a2[r][c] * q * q;
  }
};

GeneralizedNotchTable exact_table(const FirLoop& loop, const std::vector<int>& orders,
                                  double speed_hz) {
  GeneralizedNotchTable t(loop.axes, orders.size(), speed_hz, 1.0, 1);
  for (std::size_t o = 0; o < orders.size(); ++o) {
    const double w = 2.0 * kPi * speed_hz * orders[o];
    const cd g00 = loop.g(0, 0, w), g01 = loop.g(0, 1, w), g10 = loop.g(1, 0, w),
             g11 = loop.g(1, 1, w);
    const cd det = g00 * g11 - g01 * g10;
    GnfMatrix m{};
    m[0] = g11 / det;
    m[1] = -g01 / det;
    m[kMaxAxes] = -g10 / det;
    m[kMaxAxes + 1] = g00 / det;
    t.set(0, o, m);
  }
  return t;
}

struct Trace {
  // Per order, per sample: c - c* of each axis, and |c*|.
  std::vector<std::vector<std::array<cd, 2>>> error;
  std::vector<std::array<double, 2>> scale;
  long samples_per_revolution = 1;

  // Worst axis of |mean(c - c*)| / |c*| over the revolution centred on t: the mean removes the
  // ripple at the difference orders (2x, 4x), periodic in the revolution.
  [[nodiscard]] double residual(std::size_t o, double t) const {
    const long centre = std::lround(t / kTs);
    const long half = samples_per_revolution / 2;
    double worst = 0.0;
    for (std::size_t a = 0; a < 2; ++a) {
      cd sum(0.0, 0.0);
      for (long k = centre - half; k < centre - half + samples_per_revolution; ++k) {
        sum += error[o][static_cast<std::size_t>(k)][a];
      }
      worst = std::max(worst,
                       std::abs(sum) / static_cast<double>(samples_per_revolution) / scale[o][a]);
    }
    return worst;
  }
  [[nodiscard]] double final_residual(std::size_t o) const {
    return residual(o, kTs * static_cast<double>(error[o].size() - samples_per_revolution));
  }
};

// Steps the GNF on the FIR loop at constant speed; c* = -G_h^-1 D_h.
Trace run(GeneralizedNotch& gnf, const FirLoop& loop, double speed_hz, long samples) {
  const std::size_t orders = gnf.orders();
  // Comparable amplitudes: an order's coefficient is also driven, through the cross-order
  // terms of size eps / (2 Omega), by the other orders' decaying errors.
  const cd d[kMaxGnfOrders][2] = {{{0.8, -0.6}, {-0.5, 0.7}},
                                  {{0.3, 0.7}, {0.6, -0.4}},
                                  {{-0.3, 0.5}, {0.2, 0.5}},
                                  {{0.1, 0.1}, {0.1, 0.1}}};
  std::vector<std::array<cd, 2>> target(orders);
  for (std::size_t o = 0; o < orders; ++o) {
    const double w = 2.0 * kPi * speed_hz * gnf.order(o);
    const cd g00 = loop.g(0, 0, w), g01 = loop.g(0, 1, w), g10 = loop.g(1, 0, w),
             g11 = loop.g(1, 1, w);
    const cd det = g00 * g11 - g01 * g10;
    target[o][0] = -(g11 * d[o][0] - g01 * d[o][1]) / det;
    target[o][1] = -(-g10 * d[o][0] + g00 * d[o][1]) / det;
  }
  std::deque<AxisArray> u_history(2, AxisArray{});
  Trace r;
  r.error.assign(orders, {});
  r.scale.resize(orders);
  for (std::size_t o = 0; o < orders; ++o) {
    for (std::size_t a = 0; a < 2; ++a) r.scale[o][a] = std::abs(target[o][a]);
  }
  r.samples_per_revolution = std::lround(1.0 / (std::abs(speed_hz) * kTs));
  const double omega = 2.0 * kPi * speed_hz;
  for (long k = 0; k < samples; ++k) {
    const double phi = std::fmod(omega * kTs * static_cast<double>(k), 2.0 * kPi);
    GnfErrors e{};
    for (std::size_t a = 0; a < 2; ++a) {
      double v = 0.0;
      for (std::size_t b = 0; b < 2; ++b) {
        v += loop.a1[a][b] * u_history[0][b] + loop.a2[a][b] * u_history[1][b];
      }
      for (std::size_t o = 0; o < orders; ++o) {
        v += (d[o][a] * std::polar(1.0, gnf.order(o) * phi)).real();
      }
      for (std::size_t o = 0; o < orders; ++o) e[o][a] = v;
    }
    AxisArray u{};
    gnf.step(e, phi, speed_hz, u);
    u_history.pop_back();
    u_history.push_front(u);
    for (std::size_t o = 0; o < orders; ++o) {
      r.error[o].push_back(
          {gnf.coefficient(o, 0) - target[o][0], gnf.coefficient(o, 1) - target[o][1]});
    }
  }
  return r;
}

GeneralizedNotchParams params(std::vector<double> eps) {
  GeneralizedNotchParams p;
  p.axes = 2;
  p.dt_s = kTs;
  p.orders = {1, 3, 5};
  p.eps_rad_s = std::move(eps);
  return p;
}

TEST(GeneralizedNotch, EveryOrderConvergesAtItsOwnRateEpsToTheCancellingCoefficient) {
  const FirLoop loop;
  const double speed_hz = 200.0;
  const std::vector<double> eps{20.0, 40.0, 60.0};
  GeneralizedNotch gnf(params(eps), exact_table(loop, {1, 3, 5}, speed_hz));
  const Trace r = run(gnf, loop, speed_hz, 20000);  // 2 s
  for (std::size_t o = 0; o < 3; ++o) {
    // Averaged dynamics c' = -eps (c - c*): the residual is e^{-eps t} (ripple at the
    // difference orders of order eps / (2 Omega) on top).
    EXPECT_NEAR(r.residual(o, 1.0 / eps[o]), std::exp(-1.0), 0.03) << "order index " << o;
    EXPECT_NEAR(r.residual(o, 3.0 / eps[o]), std::exp(-3.0), 0.01) << "order index " << o;
    EXPECT_LT(r.final_residual(o), 1e-6) << "order index " << o;
  }
}

TEST(GeneralizedNotch, CoupledAxesConvergeDecoupledWithTheMatrixInverse) {
  FirLoop loop;
  loop.a1[0][1] = 0.5;
  loop.a1[1][0] = -0.4;
  loop.a2[0][1] = 0.2;
  GeneralizedNotch gnf(params({60.0, 60.0, 60.0}), exact_table(loop, {1, 3, 5}, 150.0));
  const Trace r = run(gnf, loop, 150.0, 15000);
  for (std::size_t o = 0; o < 3; ++o) {
    EXPECT_NEAR(r.residual(o, 1.0 / 60.0), std::exp(-1.0), 0.04);
    EXPECT_LT(r.final_residual(o), 1e-6);
  }
}

TEST(GeneralizedNotch, PhaseErrorSlowsConvergenceByItsCosineAndPast90DegDiverges) {
  const FirLoop loop;
  const double eps = 60.0;
  GeneralizedNotch slow(params({eps, eps, eps}), exact_table(loop, {1, 3, 5}, 200.0));
  ASSERT_TRUE(slow.set_phase(60.0 * kPi / 180.0));
  const Trace r = run(slow, loop, 200.0, 10000);
  // Rate eps cos(60 deg) = eps / 2: e^{-1} at t = 2 / eps.
  EXPECT_NEAR(r.residual(0, 2.0 / eps), std::exp(-1.0), 0.04);
  EXPECT_LT(r.final_residual(0), 1e-4);

  GeneralizedNotch wrong(params({eps, eps, eps}), exact_table(loop, {1, 3, 5}, 200.0));
  ASSERT_TRUE(wrong.set_phase(110.0 * kPi / 180.0));
  const Trace w = run(wrong, loop, 200.0, 5000);
  EXPECT_GT(w.final_residual(0), 10.0);
  EXPECT_FALSE(wrong.set_phase(std::numeric_limits<double>::quiet_NaN()));
}

TEST(GeneralizedNotchTable, InterpolatesLinearlyInSpeedHoldsTheEndsAndConjugatesReverse) {
  GeneralizedNotchTable t(1, 1, 10.0, 5.0, 3);
  GnfMatrix a{}, b{}, c{};
  a[0] = {1.0, 0.0};
  b[0] = {3.0, 2.0};
  c[0] = {5.0, -2.0};
  t.set(0, 0, a);
  t.set(1, 0, b);
  t.set(2, 0, c);
  GnfMatrix out{};
  t.lookup(12.5, 0, out);
  EXPECT_NEAR(std::abs(out[0] - cd(2.0, 1.0)), 0.0, 1e-12);
  t.lookup(-18.75, 0, out);  // the table is over |speed|; the notch conjugates for reverse
  EXPECT_NEAR(std::abs(out[0] - cd(4.5, -1.0)), 0.0, 1e-12);
  t.lookup(2.0, 0, out);
  EXPECT_EQ(out[0], a[0]);
  t.lookup(100.0, 0, out);
  EXPECT_EQ(out[0], c[0]);
  GnfMatrix bad{};
  bad[0] = {std::numeric_limits<double>::quiet_NaN(), 0.0};
  EXPECT_THROW(t.set(1, 0, bad), std::invalid_argument);
  EXPECT_THROW(GeneralizedNotchTable(0, 1, 0.0, 1.0, 1), std::invalid_argument);
}

TEST(GeneralizedNotch, ReverseRotationConvergesWithTheConjugatedTable) {
  const FirLoop loop;
  GeneralizedNotch gnf(params({60.0, 60.0, 60.0}), exact_table(loop, {1, 3, 5}, 200.0));
  // At -200 Hz the angle runs backwards: the FIR loop's response there is conj of the table's.
  const Trace r = run(gnf, loop, -200.0, 10000);
  for (std::size_t o = 0; o < 3; ++o) EXPECT_LT(r.final_residual(o), 1e-4);
}

TEST(GeneralizedNotch, RejectsBadParameters) {
  EXPECT_TRUE(generalized_notch_problem(params({60.0, 60.0, 60.0})).empty());
  EXPECT_FALSE(generalized_notch_problem(params({60.0, 60.0})).empty());
  EXPECT_FALSE(generalized_notch_problem(params({60.0, 600.0, 60.0})).empty());
  GeneralizedNotchParams twice = params({1.0, 1.0, 1.0});
  twice.orders = {1, 3, 3};
  EXPECT_FALSE(generalized_notch_problem(twice).empty());
  EXPECT_THROW(GeneralizedNotch(params({1.0, 1.0, 1.0}), GeneralizedNotchTable(2, 2, 0, 1, 1)),
               std::invalid_argument);
}

TEST(GeneralizedNotch, NonFiniteInputChangesNothingAndLeavesAFiniteOutput) {
  const FirLoop loop;
  GeneralizedNotch gnf(params({60.0, 60.0, 60.0}), exact_table(loop, {1, 3, 5}, 200.0));
  (void)run(gnf, loop, 200.0, 500);
  const cd before = gnf.coefficient(0, 0);
  const AxisArray out_before = gnf.output_A();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  GnfErrors e{};
  e[1][0] = nan;
  AxisArray u{};
  gnf.step(e, 0.3, 200.0, u);
  gnf.step(GnfErrors{}, nan, 200.0, u);
  gnf.step(GnfErrors{}, 0.3, std::numeric_limits<double>::infinity(), u);
  EXPECT_EQ(gnf.rejected(), 3u);
  EXPECT_EQ(gnf.coefficient(0, 0), before);
  for (std::size_t a = 0; a < kMaxAxes; ++a) {
    EXPECT_TRUE(std::isfinite(u[a]));
    EXPECT_EQ(u[a], out_before[a]);
  }
}

// The design's single-axis responses are the loop analysis's: P S for displacement, and for
// the current the ZOH amplifier lag times the delay times S (model A, one sample of delay).
TEST(GeneralizedNotchDesign, ModelAResponsesMatchTheSampledAxisLoop) {
  plant::PointMassParams pp;
  const plant::PointMassPlant plant(pp, 1);
  PidGains gains;
  gains.kp_A_per_m = 3e4;
  gains.ti_s = 0.15;
  gains.td_s = 0.0023333333333333335;
  gains.tf_s = 5.025125628140704e-07;
  const PidController pid(2, gains, kTs);
  GnfDesignSettings s;
  s.ts_s = kTs;
  s.delay_samples = 1;
  s.k_x_N_m = 2.8e6;
  s.k_i_N_A = 416.0;
  const GnfLoopModel model(plant.linearised(200.0), pid, 2, s);
  const SampledAxisLoop loop(
      plant.linearised(200.0), 0, [&pid](double w) { return pid.axis_response(0, w); }, kTs, 1);
  const double pole = std::exp(-kTs / pp.amplifier.time_constant_s);
  for (const double hz : {200.0, 600.0, 1000.0, 1250.0}) {
    const double w = 2.0 * kPi * hz;
    const cd sens = 1.0 / (1.0 + loop(w));
    const cd q = std::polar(1.0, -w * kTs);
    const cd amplifier = (1.0 - pole) * q / (1.0 - pole * q);
    const Eigen::MatrixXcd gx = model.injection_response(w, GnfObjective::kDisplacement);
    const Eigen::MatrixXcd gi = model.injection_response(w, GnfObjective::kCurrent);
    const Eigen::MatrixXcd gf = model.injection_response(w, GnfObjective::kForce);
    EXPECT_NEAR(std::abs(gx(0, 0) - loop.plant_response(w) * sens), 0.0, 1e-9 * std::abs(gx(0, 0)));
    EXPECT_NEAR(std::abs(gi(0, 0) - amplifier * q * sens), 0.0, 1e-9 * std::abs(gi(0, 0)));
    EXPECT_NEAR(std::abs(gf(0, 0) - (416.0 * gi(0, 0) + 2.8e6 * gx(0, 0))), 0.0,
                1e-9 * std::abs(gf(0, 0)));
    EXPECT_NEAR(std::abs(gx(0, 1)), 0.0, 1e-12 * std::abs(gx(0, 0)));  // x, y decoupled
    EXPECT_NEAR(std::abs(gx(1, 1) - gx(0, 0)), 0.0, 1e-12 * std::abs(gx(0, 0)));
  }
}

std::unique_ptr<Controller> shipped(const char* file, std::size_t axes) {
  const config::JsonSource src = config::load_json_file(ambd::test::repo_path(file));
  config::ObjectReader r(src, src.root, "");
  auto c = config::make_controller(r, axes, kTs);
  r.finish();
  return c;
}

// The shipped 4-axis controller: one step on 4 axes does not allocate (with speed changes, so
// the table is interpolated), and a NaN measurement leaves a finite command. The signals carry
// 2x and 4x only, so that the open-loop coefficients (no plant here) stay bounded.
TEST(GeneralizedNotchController, FourAxisStepDoesNotAllocateAndStaysFiniteOnNan) {
  auto base = shipped("config/controllers/generalized_notch_paper_a_rotor.json", 4);
  auto* c = dynamic_cast<GeneralizedNotchController*>(base.get());
  ASSERT_NE(c, nullptr);
  ASSERT_TRUE(c->enable_compensation());
  Measurement m;
  AxisArray out{};
  const AxisArray ref{};
  for (int k = 0; k < 100; ++k) c->step(m, ref, out);  // warm up
  const test::AllocationCounter counter;
  double angle = 0.0;
  for (int k = 0; k < 20000; ++k) {
    m.speed_hz = 150.0 + 1e-3 * k;
    angle = std::fmod(angle + 2.0 * kPi * m.speed_hz * kTs, 2.0 * kPi);
    m.angle_rad = angle;
    for (std::size_t a = 0; a < 4; ++a) {
      m.displacement_m[a] = 1e-6 * std::sin(2.0 * angle + static_cast<double>(a));
      m.current_A[a] = 0.1 * std::cos(4.0 * angle);
    }
    c->step(m, ref, out);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(c->compensation_status().compensating);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  Measurement bad = m;
  bad.displacement_m[1] = nan;
  bad.current_A[2] = nan;
  bad.angle_rad = nan;
  bad.speed_hz = nan;
  for (int k = 0; k < 10; ++k) {
    c->step(bad, ref, out);
    for (std::size_t a = 0; a < kMaxAxes; ++a) EXPECT_TRUE(std::isfinite(out[a])) << a;
  }
}

TEST(GeneralizedNotchController, CommandsCalibrationAndFallback) {
  auto base = shipped("config/controllers/generalized_notch_paper_a.json", 2);
  auto* c = dynamic_cast<GeneralizedNotchController*>(base.get());
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->compensation_status().compensating);
  EXPECT_TRUE(c->start_runout_calibration());
  EXPECT_FALSE(c->enable_compensation());  // not while calibrating
  EXPECT_TRUE(c->compensation_status().calibrating);
  // No revolution measured: the estimate has not settled, nothing is taken.
  EXPECT_FALSE(c->finish_runout_calibration());
  EXPECT_FALSE(c->compensation_status().calibrating);
  EXPECT_FALSE(c->runout_table().valid());
  EXPECT_TRUE(c->enable_compensation());
  EXPECT_TRUE(c->set_notch_theta(0.1));
  EXPECT_FALSE(c->set_notch_theta(std::numeric_limits<double>::infinity()));
  // A huge constant force error at 1x (not reachable by the loop: no plant here) winds the
  // coefficients past the health limit: diverged, and the controller drops to PID.
  Measurement m;
  m.speed_hz = 200.0;
  AxisArray out{};
  double angle = 0.0;
  for (int k = 0; k < 50000 && !c->diverged(); ++k) {
    angle = std::fmod(angle + 2.0 * kPi * 200.0 * kTs, 2.0 * kPi);
    m.angle_rad = angle;
    m.current_A[0] = std::cos(angle);
    c->step(m, AxisArray{}, out);
  }
  const CompensationStatus st = c->compensation_status();
  EXPECT_TRUE(st.diverged);
  EXPECT_TRUE(st.fell_back);
  EXPECT_FALSE(st.compensating);
}

}  // namespace
}  // namespace ambd::control
