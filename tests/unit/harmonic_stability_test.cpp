// Paper A's stability conditions and the eigenvalue theta map on our model of its rig
// (control/design/harmonic_stability.hpp), against the paper's design claims where they are
// consistent and against the reference model (shared/reference/model-check/REPORT.md A3, A5) where
// they are not.
#include "control/design/harmonic_stability.hpp"

#include <cmath>
#include <complex>
#include <numbers>

#include <gtest/gtest.h>

#include "control/controllers/adaptive_notch.hpp"

#include "daemon/config/json_reader.hpp"
#include "daemon/sim/harmonic_analysis.hpp"
#include "daemon/sim/scenario.hpp"
#include "tests/repo_path.hpp"

namespace ambd::control {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

daemon::HarmonicModel load(const char* scenario) {
  const sim::Scenario s = sim::load_scenario(ambd::test::repo_path(scenario));
  return daemon::harmonic_model(s);
}

// The paper's gains in SI (REPORT.md A1): K_rc 0.00174 A/A, N1 4, Q first order, eps 5, a_f 0.999.
const daemon::HarmonicModel& paper() {
  static const daemon::HarmonicModel m =
      load("config/scenarios/paper_a_compound_200hz_paper_gains.json");
  return m;
}
// The shipped compound controller (config/controllers/compound_paper_a.json).
const daemon::HarmonicModel& shipped() {
  static const daemon::HarmonicModel m = load("config/scenarios/paper_a_compound_200hz.json");
  return m;
}

HarmonicDesign notch_alone(HarmonicDesign d) {
  d.rc = false;
  d.gcm = false;
  return d;
}

// REPORT.md writes K_rc in controller units per A; with its amplifier k_w = 0.5 A/cu that is
// 0.5 A/A per cu/A.
constexpr double kAPerCu = 0.5;

TEST(HarmonicMemoryModel, IsTheDelayLineForAWholeNumberOfSamplesPerRevolution) {
  HarmonicDesign d = paper().design;  // N1 = 4, a_f = 0.999
  d.rc_tooth_1x = d.rc_params.forgetting;
  HarmonicModelOptions o;
  o.dc_tooth_removed = false;
  o.max_harmonics = 100;
  const PlaneClosedLoop loop(paper().plant, d, 200.0, o);  // N = 50
  ASSERT_TRUE(loop.rc_complete());
  ASSERT_EQ(loop.rc_harmonics(), 50);
  const double a = d.rc_params.forgetting;
  for (std::complex<double> z :
       {std::polar(1.01, 0.3), std::polar(0.98, 1.1), std::polar(1.0, 2.9)}) {
    const std::complex<double> line = std::pow(z, -46) / (1.0 - a * std::pow(z, -50));
    const std::complex<double> modal = loop.memory_read_response(z);
    EXPECT_LT(std::abs(modal - line), 1e-9 * std::abs(line)) << z;
  }
}

TEST(HarmonicStability, NotchAloneSeesThePidSensitivity) {
  // With only the notch, S1 is 1 / (1 + L) of the sampled PID loop; the notch-alone schedule
  // (config/supervisor/theta_schedule_paper_a_notch.json) has -arg S1 = -57.52 deg at 200 Hz.
  const HarmonicDesign d = notch_alone(shipped().design);
  const PlaneClosedLoop loop(shipped().plant, d, 200.0);
  const std::complex<double> s1 = loop.notch_sensitivity();
  const AxisSensitivities ax =
      axis_sensitivities(shipped().plant, d, 2.0 * std::numbers::pi * 200.0, LoopReading::kSampled);
  EXPECT_LT(std::abs(s1 - ax.s1), 1e-9);
  EXPECT_NEAR(-std::arg(s1) * kDeg, -57.52, 0.01);
}

TEST(HarmonicStability, RcConditionsInTheContinuousReadingMatchTheReferenceAndPaperArithmetic) {
  RcConditionOptions o;
  o.reading = LoopReading::kContinuous;
  o.with_q = false;
  const RcCondition c = evaluate_rc_condition(paper().plant, paper().design, o);
  // REPORT A3, paper style: gamma 170 .. 244 deg (the paper: 139.4 .. 250.1), bound 0.0248 cu/A.
  EXPECT_TRUE(c.phase_ok);
  EXPECT_NEAR(c.gamma_min_deg, 170.0, 1.0);
  EXPECT_NEAR(c.gamma_max_deg, 244.0, 1.0);
  EXPECT_NEAR(c.bound_paper, 0.0248 * kAPerCu, 0.03 * 0.0248 * kAPerCu);
  // The paper's own numbers are consistent: 2 min|cos gamma| / max(K_b L) = 2 x 0.342 / 1.6.
  EXPECT_NEAR(2.0 * std::abs(std::cos(250.1 / kDeg)) / 1.6, 0.428, 0.005);
  // Its K_rc = 0.06 is 14 % of that bound; REPORT A1's SI reading keeps the ratio.
  EXPECT_NEAR(paper().design.rc_params.gain_A_per_A / c.bound_paper, 0.06 / 0.428, 0.005);
}

TEST(HarmonicStability, SampledRcBoundIsAboutThreeTimesSmaller) {
  RcConditionOptions paper_style;
  paper_style.reading = LoopReading::kContinuous;
  paper_style.with_q = false;
  const RcCondition cont = evaluate_rc_condition(paper().plant, paper().design, paper_style);
  RcConditionOptions o;  // sampled, Q, up to Nyquist
  o.speed_hz = 200.0;
  const RcCondition s = evaluate_rc_condition(paper().plant, paper().design, o);
  // REPORT A3: gamma 96.7 .. 269.7 deg, bound 0.0084 cu/A.
  EXPECT_TRUE(s.phase_ok);
  EXPECT_NEAR(s.gamma_min_deg, 96.7, 0.5);
  EXPECT_NEAR(s.gamma_max_deg, 269.7, 0.5);
  EXPECT_NEAR(s.bound_pointwise, 0.0084 * kAPerCu, 0.03 * 0.0084 * kAPerCu);
  EXPECT_GT(cont.bound_paper / s.bound_pointwise, 2.5);
  EXPECT_LT(cont.bound_paper / s.bound_pointwise, 3.5);
  // The paper's form (32) degenerates in the sampled loop: gamma reaches 270 deg at Nyquist.
  EXPECT_LT(s.bound_paper, 0.1 * s.bound_pointwise);
  // The eigenvalues of PID + RC agree with the small-gain bound (REPORT A3: stable at 1x the
  // discrete bound, unstable at 2x).
  HarmonicDesign d = paper().design;
  d.anf = false;
  d.gcm = false;
  const PlaneClosedLoop loop(paper().plant, d, 200.0);
  EXPECT_LT(loop.spectral_radius(0.0, d.eps_rad_s, 0.9 * s.bound_small_gain), 1.0);
  EXPECT_GT(loop.spectral_radius(0.0, d.eps_rad_s, 1.5 * s.bound_small_gain), 1.0);
}

TEST(HarmonicStability, LeadRange) {
  // Sampled: of the whole leads only N1 = 4 satisfies (31) (REPORT A3: 3 fails above 3551
  // rad/s, 5 near Nyquist).
  RcConditionOptions o;
  o.speed_hz = 200.0;
  const auto sampled = rc_lead_range(paper().plant, paper().design, o, 2.0, 6.0, 0.05);
  ASSERT_EQ(sampled.size(), 1u);
  EXPECT_LE(sampled[0].from_samples, 4.0);
  EXPECT_GE(sampled[0].to_samples, 4.0);
  EXPECT_GT(sampled[0].from_samples, 3.0);
  EXPECT_LT(sampled[0].to_samples, 5.0);
  // Continuous (the paper's reading): the paper finds 2.8 < N1 < 5.9; our consistent reading of
  // its values keeps the lower end below 2.8 but (31) fails at 1e4 rad/s beyond N1 ~ 4.45.
  RcConditionOptions c;
  c.reading = LoopReading::kContinuous;
  c.with_q = false;
  const auto cont = rc_lead_range(paper().plant, paper().design, c, 0.0, 8.0, 0.05);
  ASSERT_EQ(cont.size(), 1u);
  EXPECT_LT(cont[0].from_samples, 2.8);
  EXPECT_GT(cont[0].to_samples, 4.3);
  EXPECT_LT(cont[0].to_samples, 4.6);
}

TEST(HarmonicStability, PaperThetaMinus170AtTwoHundredHz) {
  const HarmonicDesign d = notch_alone(paper().design);
  const PlaneClosedLoop loop(paper().plant, d, 200.0);
  const double theta_paper = -170.0 / kDeg;
  const double theta_here = theta_from_paper_a_rad(theta_paper);  // 10 deg
  const NotchCondition n = notch_condition(loop, theta_here);
  // In the paper's sign reading (its notch sign, corrected eq (35)) -170 deg satisfies (36):
  // 90 - |57.5 + 10| = 22.5 deg.
  EXPECT_NEAR(n.margin_deg, 22.5, 0.2);
  EXPECT_LT(loop.spectral_radius(theta_here), 1.0);
  // As printed, |arg S1 - theta_paper| < 90 deg with our S1 fails by 42.5 deg...
  EXPECT_NEAR(n.paper_printed_margin_deg, -42.5, 0.2);
  // ... and -170 deg in our convention (no 180 deg shift) diverges, notch alone and in the full
  // scheme (REPORT A4).
  EXPECT_LT(notch_condition(loop, theta_paper).margin_deg, 0.0);
  EXPECT_GT(loop.spectral_radius(theta_paper), 1.0);
  const PlaneClosedLoop full(paper().plant, paper().design, 200.0);
  EXPECT_GT(full.spectral_radius(theta_paper), 1.0);
}

void expect_interval(const ThetaStability& t, double from_deg, double to_deg, double tol_deg) {
  ASSERT_EQ(t.stable.size(), 1u) << t.speed_hz;
  EXPECT_NEAR(wrap_deg(t.stable[0].from_deg - from_deg), 0.0, tol_deg) << t.speed_hz << " Hz";
  EXPECT_NEAR(wrap_deg(t.stable[0].to_deg - to_deg), 0.0, tol_deg) << t.speed_hz << " Hz";
}

TEST(HarmonicStability, NotchAloneThetaMapMatchesFirstOrderAndReferenceA5) {
  // Notch alone (PID + ANF, eps 5) the eigenvalue interval is (36)'s -arg S1 -+ 90 deg to within
  // a degree. REPORT A5 case A (5 deg grid; its edges lie within 5 deg outside its intervals)
  // finds the lower edge 5 to 7 deg higher: its notch is eq (15)'s single-axis realisation
  // (quadrature assumed), ours the two-input notch of adaptive_notch.hpp.
  const HarmonicDesign d = notch_alone(paper().design);
  ThetaScanOptions o;
  o.grid_deg = 10.0;
  const double reference[3][3] = {
      {50.0, 135.0, -50.0}, {200.0, -140.0, 35.0}, {250.0, -120.0, 50.0}};
  for (const auto& r : reference) {
    const ThetaStability t = theta_stability(paper().plant, d, r[0], o);
    expect_interval(t, t.first_order.from_deg, t.first_order.to_deg, 1.0);
    expect_interval(t, r[1] - 2.5, r[2] + 2.5, 7.5);
  }
}

TEST(HarmonicStability, FullSchemeThetaMapMatchesReferenceA5) {
  // REPORT A5 case B, a_f = 0.999: 50 Hz [130 .. -50], 100 Hz [165 .. -15], 200 Hz [-125, 50].
  ThetaScanOptions o;
  o.grid_deg = 10.0;
  expect_interval(theta_stability(paper().plant, paper().design, 50.0, o), 127.5, -47.5, 3.5);
  expect_interval(theta_stability(paper().plant, paper().design, 100.0, o), 162.5, -12.5, 4.0);
  expect_interval(theta_stability(paper().plant, paper().design, 200.0, o), -127.5, 47.5, 3.5);
  // Where we disagree: at 250 Hz the reference finds [-100, 75]; our loop is stable down to
  // -109 deg (its G1 has a DC block and its memory an emptied DC tooth, REPORT A6.2).
  const ThetaStability t = theta_stability(paper().plant, paper().design, 250.0, o);
  ASSERT_EQ(t.stable.size(), 1u);
  EXPECT_NEAR(t.stable[0].to_deg, 72.5, 3.5);
  EXPECT_LT(t.stable[0].from_deg, -105.0);
  EXPECT_GT(t.stable[0].from_deg, -115.0);
}

TEST(HarmonicStability, NeitherPaperThetaIsStableAt140Hz) {
  // The paper switches between theta_paper = 0 and -170 deg (here 180 and 10 deg). Near 140 Hz
  // neither is stable, notch alone or in the shipped full scheme: a table is needed.
  ThetaScanOptions o;
  o.grid_deg = 10.0;
  for (const HarmonicDesign& d : {notch_alone(paper().design), shipped().design}) {
    const ThetaStability t = theta_stability(shipped().plant, d, 140.0, o);
    ASSERT_TRUE(t.found);
    for (double paper_deg : {0.0, -170.0}) {
      const double here_deg = theta_from_paper_a_rad(paper_deg / kDeg) * kDeg;
      for (const ThetaInterval& i : t.stable) EXPECT_FALSE(i.contains(here_deg)) << here_deg;
      const PlaneClosedLoop loop(shipped().plant, d, 140.0);
      EXPECT_GT(loop.spectral_radius(here_deg / kDeg), 1.0) << here_deg;
    }
    EXPECT_GT(t.margin_deg, 60.0);
    EXPECT_LT(t.spectral_radius, 1.0);
  }
}

TEST(HarmonicStability, FirstOrderConditionAndEigenvaluesDisagreeForTheFullScheme) {
  // (36) predicts -arg S1 -+ 90 deg; for the full scheme the eigenvalue interval is shifted
  // (REPORT A5: the first-order test does not predict case B).
  ThetaScanOptions o;
  o.grid_deg = 10.0;
  const ThetaStability t = theta_stability(shipped().plant, shipped().design, 200.0, o);
  ASSERT_EQ(t.stable.size(), 1u);
  EXPECT_GT(std::abs(wrap_deg(t.stable[0].centre_deg() - t.first_order.centre_deg())), 20.0);
  EXPECT_TRUE(t.stable[0].contains(-55.0));  // the shipped theta
}

TEST(HarmonicStability, ScheduleIsUnwrappedAlongTheSpeeds) {
  ThetaScanOptions o;
  o.grid_deg = 15.0;
  o.edge_tolerance_deg = 1.0;
  const auto table = theta_schedule(shipped().plant, shipped().design, 100.0, 300.0, 100.0, o);
  ASSERT_EQ(table.size(), 3u);
  for (std::size_t k = 1; k < table.size(); ++k) {
    EXPECT_LT(std::abs(table[k].theta_deg - table[k - 1].theta_deg), 180.0);
  }
  EXPECT_THROW((void)theta_schedule(shipped().plant, shipped().design, 0.0, 10.0, 1.0, o),
               std::invalid_argument);
}

}  // namespace
}  // namespace ambd::control

namespace ambd::control {
namespace {

TEST(HarmonicStability, EigenvalueGainLimitOfTheFullSchemeSitsAtTheSmallGainBound) {
  // The full scheme loses stability close to (32)'s sampled small-gain bound at 200 Hz (the RC
  // mode near 1.1 kHz), lower at 50 Hz where the RC's 1x tooth and the notch interact.
  RcConditionOptions o;
  o.speed_hz = 200.0;
  o.points = 6000;
  for (const daemon::HarmonicModel* m : {&paper(), &shipped()}) {
    const double bound = evaluate_rc_condition(m->plant, m->design, o).bound_small_gain;
    const PlaneClosedLoop at200(m->plant, m->design, 200.0);
    const double limit200 = rc_gain_limit(at200, m->design.theta_rad, 0.1);
    EXPECT_GT(limit200, 0.9 * bound);
    EXPECT_LT(limit200, 1.1 * bound);
    EXPECT_GT(at200.spectral_radius(m->design.theta_rad, m->design.eps_rad_s, 1.05 * limit200),
              1.0);
    const PlaneClosedLoop at50(m->plant, m->design, 50.0);
    EXPECT_LT(rc_gain_limit(at50, m->design.theta_rad, 0.1), 0.9 * limit200);
    // The shipped gain is inside at both speeds.
    EXPECT_LT(m->design.rc_params.gain_A_per_A, rc_gain_limit(at50, m->design.theta_rad, 0.1));
  }
}

}  // namespace
}  // namespace ambd::control

namespace ambd::control {
namespace {

TEST(HarmonicStability, ShippedGainIsInsideTheEigenvalueLimitAlongTheScheduledRamp) {
  // The ramp (paper_a_compound_ramp_scheduled.json) runs 50 -> 300 Hz with theta from the
  // shipped schedule; the shipped K_rc must be inside the eigenvalue limit at each speed there
  // (at the scheduled theta: 0.0144 A/A at 50 Hz is the least, 0.019-0.022 from 100 Hz up,
  // against 0.0101).
  const config::JsonSource schedule = config::load_json_file(
      ambd::test::repo_path("config/supervisor/theta_schedule_paper_a_compound.json"));
  int checked = 0;
  for (const nlohmann::json& p : schedule.root.at("points")) {
    const double speed_hz = p.at("speed_hz").get<double>();
    if (speed_hz < 50.0 || speed_hz > 300.0 || std::fmod(speed_hz, 50.0) != 0.0) continue;
    SCOPED_TRACE(speed_hz);
    const double theta_rad = p.at("theta_deg").get<double>() * std::numbers::pi / 180.0;
    const PlaneClosedLoop loop(shipped().plant, shipped().design, speed_hz);
    EXPECT_LT(1.2 * shipped().design.rc_params.gain_A_per_A, rc_gain_limit(loop, theta_rad, 0.1));
    ++checked;
  }
  EXPECT_EQ(checked, 6);
}

}  // namespace
}  // namespace ambd::control
