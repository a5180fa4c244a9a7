// The compound controller in closed loop with model A (PointMassPlant with paper A's values and
// the model check's disturbances), stepped as the simulator steps it (one sample of computation
// delay). Checked against the physics: PID + RC removes the harmonic currents but leaves
// k_x x(1x); the full compound removes the harmonic forces once the 1x runout is known; the
// slow-roll calibration measures the plant's runout; a wrong notch phase is caught and the
// controller falls back to PID with the rotor still levitated; the hand-over is bumpless; and a
// period allocates nothing.
#include "control/controllers/compound_controller.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control/plant/point_mass_plant.hpp"
#include "paper_a_compound_params.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;
constexpr double kPi = std::numbers::pi;

plant::PointMassParams paper_a_plant(bool noise = false) {
  plant::PointMassParams p;
  p.unbalance_eccentricity_m = 1.33e-6;
  p.runout = {{1, 0.20e-6, 0.0}, {3, 0.157e-6, 0.0}, {5, 0.090e-6, 0.0}};
  if (!noise) p.noise = {0.0, 0.0};
  return p;
}

CompoundControllerParams paper_a_compound() {
  return test::paper_a_compound_params();
}

// Plant + controller as ambd simulate runs them.
class Rig {
 public:
  Rig(const plant::PointMassParams& pp, const CompoundControllerParams& cp)
      : plant_(pp, 7), controller_(cp) {
    plant_.place_rotor(0.0, 0.0);
    controller_.reset();
  }

  // Runs for seconds at speed_hz; if record, keeps x-axis current and force samples.
  void run(double seconds, double speed_hz, bool record = false) {
    plant_.set_speed_hz(speed_hz);
    current_.clear();
    force_.clear();
    std::vector<double> sig(plant_.signal_names().size());
    const long steps = std::lround(seconds / kTs);
    for (long k = 0; k < steps; ++k) {
      const Measurement m = plant_.sample();
      AxisArray cmd{};
      controller_.step(m, AxisArray{}, cmd);
      commands_.push_back(cmd[0]);
      if (record) {
        plant_.signals(sig);
        current_.push_back(sig[2]);  // i_x
        force_.push_back(sig[4]);    // f_x
      }
      const AxisArray applied = delayed_;
      delayed_ = cmd;
      plant_.step(kTs, applied);
      max_abs_x_ = std::max(max_abs_x_, std::abs(plant_.state()(0)));
    }
  }

  // Amplitude of harmonic `order` of a recorded signal (whole revolutions: 50 samples at 200 Hz).
  static double harmonic(const std::vector<double>& s, double speed_hz, int order) {
    std::complex<double> acc = 0.0;
    for (std::size_t k = 0; k < s.size(); ++k) {
      acc += s[k] * std::polar(1.0, -2.0 * kPi * speed_hz * order * static_cast<double>(k) * kTs);
    }
    return 2.0 * std::abs(acc) / static_cast<double>(s.size());
  }

  plant::PointMassPlant plant_;
  CompoundController controller_;
  AxisArray delayed_{};
  std::vector<double> current_, force_, commands_;
  double max_abs_x_ = 0.0;
};

double db(double ratio) {
  return 20.0 * std::log10(ratio);
}

TEST(CompoundController, PidPlusRcRemovesTheHarmonicCurrentsButNotTheStiffnessForce) {
  CompoundControllerParams cp = paper_a_compound();
  cp.parts = {true, false, false, false};
  Rig rig(paper_a_plant(), cp);
  rig.run(1.0, 200.0);
  rig.run(0.2, 200.0, true);
  const std::vector<double> i0 = rig.current_, f0 = rig.force_;
  ASSERT_TRUE(rig.controller_.enable_compensation());
  rig.run(0.5, 200.0);
  rig.run(0.2, 200.0, true);
  for (int h : {1, 3, 5}) {
    EXPECT_LT(db(Rig::harmonic(rig.current_, 200.0, h) / Rig::harmonic(i0, 200.0, h)), -40.0)
        << "current " << h << "x";
  }
  // The 1x force is left at k_x x(1x): about 26 dB below PID only (REPORT.md A4), not more.
  const double f1 = db(Rig::harmonic(rig.force_, 200.0, 1) / Rig::harmonic(f0, 200.0, 1));
  EXPECT_NEAR(f1, -26.0, 1.5);
}

TEST(CompoundController, CompoundRemovesTheHarmonicForcesWithTheRunoutKnown) {
  Rig rig(paper_a_plant(), paper_a_compound());
  RunoutTable table = rig.controller_.runout_table();
  ASSERT_TRUE(table.set_sine(0, 0, 0.20e-6, 0.0));         // x: 0.2 sin(phi)
  ASSERT_TRUE(table.set_sine(1, 0, 0.20e-6, -kPi / 2.0));  // y lags by 90 deg
  ASSERT_TRUE(rig.controller_.load_runout_table(table));
  rig.run(1.0, 200.0);
  rig.run(0.2, 200.0, true);
  const std::vector<double> f0 = rig.force_;
  ASSERT_TRUE(rig.controller_.enable_compensation());
  rig.run(0.5, 200.0);
  rig.run(0.2, 200.0, true);
  for (int h : {1, 3, 5}) {
    EXPECT_LT(db(Rig::harmonic(rig.force_, 200.0, h) / Rig::harmonic(f0, 200.0, h)), -40.0)
        << "force " << h << "x";
  }
  // The 1x current is the one that cancels k_x x: (k_x / k_i) 1.33 um = 9 mA.
  EXPECT_NEAR(Rig::harmonic(rig.current_, 200.0, 1), 2.8e6 / 416.0 * 1.33e-6, 1.5e-3);
  EXPECT_FALSE(rig.controller_.diverged());
}

TEST(CompoundController, WithoutTheRunoutTheResidualForceIsKxTimesTheRunout) {
  CompoundControllerParams cp = paper_a_compound();
  cp.parts.runout = false;
  Rig rig(paper_a_plant(), cp);
  rig.run(1.0, 200.0);
  ASSERT_TRUE(rig.controller_.enable_compensation());
  rig.run(1.0, 200.0);
  rig.run(0.2, 200.0, true);
  EXPECT_NEAR(Rig::harmonic(rig.force_, 200.0, 1), 2.8e6 * 0.20e-6, 0.1 * 2.8e6 * 0.20e-6);
}

TEST(CompoundController, SlowRollCalibrationMeasuresThePlantsRunout) {
  Rig rig(paper_a_plant(true), paper_a_compound());
  rig.run(1.0, 2.0);
  ASSERT_TRUE(rig.controller_.start_runout_calibration());
  EXPECT_TRUE(rig.controller_.compensation_status().calibrating);
  EXPECT_FALSE(rig.controller_.enable_compensation());  // not while calibrating
  rig.run(3.0, 2.0);
  ASSERT_TRUE(rig.controller_.finish_runout_calibration());
  const RunoutTable& t = rig.controller_.runout_table();
  ASSERT_TRUE(t.valid());
  // Plant: x 0.2 sin(phi), y 0.2 sin(phi - 90 deg). The residual is the free rotor's unbalance
  // response m e W^2 / (m W^2 + k_x) = 0.002 um at 2 Hz, plus noise.
  EXPECT_NEAR(t.amplitude_m(0, 0), 0.2e-6, 0.005e-6);
  EXPECT_NEAR(t.sine_phase_rad(0, 0), 0.0, 1.5 * kPi / 180.0);
  EXPECT_NEAR(t.amplitude_m(1, 0), 0.2e-6, 0.005e-6);
  EXPECT_NEAR(t.sine_phase_rad(1, 0), -kPi / 2.0, 1.5 * kPi / 180.0);
}

TEST(CompoundController, WrongNotchPhaseIsCaughtAndFallsBackToPid) {
  CompoundControllerParams cp = paper_a_compound();
  cp.notch.theta_rad += kPi;  // the paper's sign convention taken literally
  Rig rig(paper_a_plant(), cp);
  rig.run(1.0, 200.0);
  ASSERT_TRUE(rig.controller_.enable_compensation());
  rig.run(2.0, 200.0);
  const CompensationStatus s = rig.controller_.compensation_status();
  EXPECT_TRUE(s.diverged);
  EXPECT_TRUE(s.fell_back);
  EXPECT_FALSE(s.compensating);
  EXPECT_TRUE(rig.controller_.diverged());
  EXPECT_LT(rig.max_abs_x_, 50e-6);  // far inside the 250 um clearance
  // Back under PID, the 1x current returns to the PID-only level.
  rig.run(0.2, 200.0, true);
  EXPECT_NEAR(db(Rig::harmonic(rig.current_, 200.0, 1)), -14.8, 1.0);
  // Enabling again clears the latch.
  rig.controller_.set_notch_theta(paper_a_compound().notch.theta_rad);
  ASSERT_TRUE(rig.controller_.enable_compensation());
  EXPECT_FALSE(rig.controller_.diverged());
}

TEST(CompoundController, DropToPidIsBumpless) {
  Rig rig(paper_a_plant(), paper_a_compound());
  rig.run(1.0, 200.0);
  ASSERT_TRUE(rig.controller_.enable_compensation());
  rig.run(0.6, 200.0);
  const double before = rig.commands_.back();
  rig.controller_.drop_to_pid();
  EXPECT_FALSE(rig.controller_.compensating());
  rig.run(0.02, 200.0);
  const std::size_t first = rig.commands_.size() - 200;  // the first PID-only command
  // The PID's own change from one period to the next once it sees the harmonics again (its D
  // term follows the 5x runout at 1 kHz): the jump at the hand-over is no larger.
  double natural = 0.0;
  for (std::size_t k = first + 1; k < rig.commands_.size(); ++k) {
    natural = std::max(natural, std::abs(rig.commands_[k] - rig.commands_[k - 1]));
  }
  const double jump = std::abs(rig.commands_[first] - before);
  EXPECT_LT(jump, natural);
  // Tracking without the re-steps would jump by kd x_hat / Ts: about 0.9 A for 1.3 um.
  EXPECT_LT(jump, 0.1);
  // No offset is left: over the next 20 ms the command's mean is the PID's DC (~0 on x).
  double mean = 0.0;
  for (std::size_t k = first; k < rig.commands_.size(); ++k) mean += rig.commands_[k];
  EXPECT_LT(std::abs(mean / 200.0), 0.01);
}

TEST(CompoundController, ResetKeepsTheRunoutTable) {
  CompoundController c(paper_a_compound());
  RunoutTable table = c.runout_table();
  ASSERT_TRUE(table.set_sine(0, 0, 0.2e-6, 0.0));
  ASSERT_TRUE(c.load_runout_table(table));
  c.reset();
  EXPECT_TRUE(c.runout_table().valid());
  EXPECT_NEAR(c.runout_table().amplitude_m(0, 0), 0.2e-6, 1e-15);
  const std::array<int, 2> other{1, 3};
  EXPECT_FALSE(c.load_runout_table(RunoutTable(2, other)));
}

TEST(CompoundController, RejectsInconsistentParts) {
  CompoundControllerParams p = paper_a_compound();
  p.parts = {false, true, true, true};  // G_cm without the RC
  EXPECT_THROW(CompoundController{p}, std::invalid_argument);
  p = paper_a_compound();
  p.axes = 3;
  EXPECT_THROW(CompoundController{p}, std::invalid_argument);
  p = paper_a_compound();
  p.rc.dt_s = 2e-4;
  EXPECT_THROW(CompoundController{p}, std::invalid_argument);
}

TEST(CompoundController, NothingNonFiniteLeaves) {
  CompoundController c(paper_a_compound());
  ASSERT_TRUE(c.enable_compensation());
  Measurement m;
  m.speed_hz = 200.0;
  AxisArray out{};
  for (int k = 0; k < 1000; ++k) {
    m.angle_rad = std::fmod(2.0 * kPi * 200.0 * k * kTs, 2.0 * kPi);
    m.displacement_m[0] = k % 7 == 0 ? std::nan("") : 1e-6 * std::cos(m.angle_rad);
    m.current_A[1] = k % 11 == 0 ? std::numeric_limits<double>::infinity() : 0.0;
    c.step(m, AxisArray{}, out);
    for (double v : out) ASSERT_TRUE(std::isfinite(v));
  }
}

CompoundControllerParams model_c_compound() {
  CompoundControllerParams p = paper_a_compound();
  p.axes = 4;
  p.bearing_mix_own = 0.5 * (1.0 + 0.123 / 0.168);
  p.bearing_mix_other = 0.5 * (1.0 - 0.123 / 0.168);
  return p;
}

// Runs a four-axis controller open loop on displacements made of a translational whirl (both
// planes in phase) and a conical one (in antiphase); returns every command of axis xA.
std::vector<double> four_axis_commands(CompoundController& c, double translational_m,
                                       double conical_m) {
  Measurement m;
  m.speed_hz = 200.0;
  AxisArray out{};
  std::vector<double> commands;
  EXPECT_TRUE(c.enable_compensation());
  for (int k = 0; k < 3000; ++k) {
    const double phase = 2.0 * kPi * m.speed_hz * k * kTs;
    m.angle_rad = std::fmod(phase, 2.0 * kPi);
    const double tx = translational_m * std::cos(phase), ty = translational_m * std::sin(phase);
    const double cx = conical_m * std::cos(phase + 1.0), cy = conical_m * std::sin(phase + 1.0);
    m.displacement_m = {tx + cx, ty + cy, tx - cx, ty - cy};
    for (std::size_t a = 0; a < 4; ++a) m.current_A[a] = 0.3 * m.displacement_m[a] / 1e-6;
    c.step(m, AxisArray{}, out);
    commands.push_back(out[0]);
  }
  return commands;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
  return worst;
}

// The modal notch is a change of coordinates: with the conical phase equal to the translational
// one it is the per-plane notch exactly (the notch is linear), and the conical phase acts on the
// antiphase (tilt) part of the motion only.
TEST(CompoundController, ModalNotchWithOnePhaseIsThePlaneNotch) {
  CompoundControllerParams planes = model_c_compound();
  CompoundControllerParams modal = planes;
  modal.modal_notch = true;
  modal.conical_theta_rad = planes.notch.theta_rad;
  CompoundController a(planes), b(modal);
  const std::vector<double> ua = four_axis_commands(a, 1e-6, 0.4e-6);
  const std::vector<double> ub = four_axis_commands(b, 1e-6, 0.4e-6);
  EXPECT_LT(max_difference(ua, ub), 1e-9);
  EXPECT_GT(std::abs(ua.back()), 1e-3);
}

TEST(CompoundController, ConicalNotchPhaseActsOnTheTiltOnly) {
  CompoundControllerParams modal = model_c_compound();
  modal.modal_notch = true;
  modal.conical_theta_rad = modal.notch.theta_rad;
  CompoundControllerParams turned = modal;
  turned.conical_theta_rad = modal.notch.theta_rad + 1.5;
  {
    CompoundController a(modal), b(turned);
    EXPECT_LT(max_difference(four_axis_commands(a, 1e-6, 0.0), four_axis_commands(b, 1e-6, 0.0)),
              1e-12);
  }
  CompoundController a(modal), b(turned);
  EXPECT_GT(
      max_difference(four_axis_commands(a, 1e-6, 0.4e-6), four_axis_commands(b, 1e-6, 0.4e-6)),
      1e-3);
  CompoundController c(turned);
  EXPECT_TRUE(c.set_conical_notch_theta(modal.notch.theta_rad));
  EXPECT_FALSE(c.set_conical_notch_theta(std::nan("")));
  CompoundController planes(model_c_compound());
  EXPECT_FALSE(planes.set_conical_notch_theta(0.0));
}

TEST(CompoundController, ModalNotchNeedsTwoPlanes) {
  CompoundControllerParams p = paper_a_compound();
  p.modal_notch = true;
  EXPECT_THROW(CompoundController{p}, std::invalid_argument);
}

class FourAxes : public ::testing::TestWithParam<bool> {};

TEST_P(FourAxes, StepAllocatesNothing) {
  CompoundControllerParams p = model_c_compound();
  p.runout_orders = {1, 3, 5};
  p.modal_notch = GetParam();
  CompoundController c(p);
  Measurement m;
  m.speed_hz = 230.0;
  AxisArray out{};
  auto run = [&](int steps, int offset) {
    for (int k = offset; k < offset + steps; ++k) {
      const double phase = 2.0 * kPi * m.speed_hz * k * kTs;
      m.angle_rad = std::fmod(phase, 2.0 * kPi);
      for (std::size_t a = 0; a < 4; ++a) {
        const double shift = static_cast<double>(a);
        m.displacement_m[a] = 1e-6 * std::cos(phase + 0.5 * shift) + 1e-7 * std::sin(3 * phase);
        m.current_A[a] = 0.1 * std::sin(phase + 0.3 * shift);
      }
      c.step(m, AxisArray{}, out);
    }
  };
  const test::AllocationCounter counter;
  ASSERT_TRUE(c.start_runout_calibration());
  run(20000, 0);
  (void)c.finish_runout_calibration();                 // open loop: it need not settle
  ASSERT_TRUE(c.load_runout_table(c.runout_table()));  // so that the subtraction runs too
  ASSERT_TRUE(c.enable_compensation());
  run(60000, 20000);
  (void)c.set_notch_theta(0.1);
  (void)c.set_conical_notch_theta(0.2);
  (void)c.set_forgetting(0.999);
  c.drop_to_pid();
  run(20000, 80000);
  EXPECT_EQ(counter.allocations(), 0u);
}

INSTANTIATE_TEST_SUITE_P(CompoundController, FourAxes, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& param) {
                           return param.param ? "Modal" : "Planes";
                         });

}  // namespace
}  // namespace ambd::control
