// Each injector of daemon/rig/fault_injector.hpp really happens: the sample, the command or the
// plant shows it, only while it is active, and the healthy signal comes back after it; the
// FaultRig (daemon/rig/fault_rig.hpp) applies them around any rig, the sim rig or another.
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control/plant/point_mass_plant.hpp"
#include "daemon/rig/fault_injector.hpp"
#include "daemon/rig/fault_rig.hpp"
#include "daemon/rig/sim_rig.hpp"

namespace ambd::daemon {
namespace {

constexpr double kTs = 1e-4;

FaultSpec sensor_fault(FaultComponent c, FaultKind k, std::size_t axis = 0) {
  FaultSpec f;
  f.t_s = 0.01;
  f.duration_s = 0.01;
  f.component = c;
  f.axis = axis;
  f.kind = k;
  return f;
}

// A healthy reading that changes every period, so stuck and delayed are visible.
control::Measurement healthy(long k) {
  control::Measurement m;
  const double t = static_cast<double>(k) * kTs;
  m.displacement_m = {1e-6 * std::sin(2e3 * t), 2e-6 * std::cos(2e3 * t), 0.0, 0.0};
  m.current_A = {0.1 + t, 0.2 - t, 0.0, 0.0};
  m.speed_hz = 100.0 + t;
  return m;
}

// Runs periods 0..n-1 and returns the corrupted samples.
std::vector<control::Measurement> run(FaultInjector& inj, long n) {
  std::vector<control::Measurement> out;
  for (long k = 0; k < n; ++k) {
    inj.begin_period(static_cast<double>(k) * kTs);
    control::Measurement m = healthy(k);
    inj.corrupt(m);
    out.push_back(m);
  }
  return out;
}

bool in_fault(long k) {
  return k >= 100 && k < 200;
}  // t_s 0.01, duration 0.01

TEST(FaultInjector, DisplacementOffReadsZeroOnlyWhileActive) {
  FaultInjector inj({sensor_fault(FaultComponent::kDisplacementSensor, FaultKind::kOff, 1)}, 2, 1);
  const auto out = run(inj, 300);
  for (long k = 0; k < 300; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_EQ(out[i].displacement_m[1], in_fault(k) ? 0.0 : healthy(k).displacement_m[1]) << k;
    EXPECT_EQ(out[i].displacement_m[0], healthy(k).displacement_m[0]);  // the other axis
  }
}

TEST(FaultInjector, StuckHoldsTheReadingAtOnset) {
  FaultInjector inj({sensor_fault(FaultComponent::kDisplacementSensor, FaultKind::kStuck)}, 2, 1);
  const auto out = run(inj, 300);
  for (long k = 100; k < 200; ++k) {
    EXPECT_EQ(out[static_cast<std::size_t>(k)].displacement_m[0], healthy(100).displacement_m[0]);
  }
  EXPECT_EQ(out[250].displacement_m[0], healthy(250).displacement_m[0]);
}

TEST(FaultInjector, GarbageIsNaNOrBoundedRandom) {
  FaultSpec nan = sensor_fault(FaultComponent::kCurrentSensor, FaultKind::kGarbage, 0);
  FaultSpec bounded = sensor_fault(FaultComponent::kCurrentSensor, FaultKind::kGarbage, 1);
  bounded.value = 5.0;
  FaultInjector inj({nan, bounded}, 2, 3);
  const auto out = run(inj, 300);
  double lo = 0.0, hi = 0.0;
  for (long k = 100; k < 200; ++k) {
    const auto& m = out[static_cast<std::size_t>(k)];
    EXPECT_TRUE(std::isnan(m.current_A[0]));
    EXPECT_LE(std::abs(m.current_A[1]), 5.0);
    lo = std::min(lo, m.current_A[1]);
    hi = std::max(hi, m.current_A[1]);
  }
  EXPECT_LT(lo, -3.0);  // 100 uniform draws in +-5 reach past +-3 (p of not: 0.8^100)
  EXPECT_GT(hi, 3.0);
  EXPECT_EQ(out[50].current_A[0], healthy(50).current_A[0]);
}

TEST(FaultInjector, NoiseBurstHasItsRms) {
  FaultSpec f = sensor_fault(FaultComponent::kDisplacementSensor, FaultKind::kNoise);
  f.duration_s = 1.0;
  f.sigma = 3e-6;
  FaultInjector inj({f}, 2, 5);
  const auto out = run(inj, 10100);
  double sum2 = 0.0;
  for (long k = 100; k < 10100; ++k) {
    const double d =
        out[static_cast<std::size_t>(k)].displacement_m[0] - healthy(k).displacement_m[0];
    sum2 += d * d;
  }
  EXPECT_NEAR(std::sqrt(sum2 / 10000.0), 3e-6, 3e-6 * 0.03);  // 1e4 deviates: 0.7 % sd
}

TEST(FaultInjector, DelayedIsTheReadingDelaySamplesOld) {
  FaultSpec f = sensor_fault(FaultComponent::kSpeedSignal, FaultKind::kDelayed);
  f.delay_samples = 7;
  FaultInjector inj({f}, 2, 1);
  const auto out = run(inj, 300);
  for (long k = 100; k < 200; ++k) {
    EXPECT_DOUBLE_EQ(out[static_cast<std::size_t>(k)].speed_hz, healthy(k - 7).speed_hz);
  }
  EXPECT_DOUBLE_EQ(out[99].speed_hz, healthy(99).speed_hz);
}

TEST(FaultInjector, SpeedOffIsNaNAndIntermittentFollowsItsDuty) {
  FaultSpec off = sensor_fault(FaultComponent::kSpeedSignal, FaultKind::kOff);
  FaultSpec inter = sensor_fault(FaultComponent::kDisplacementSensor, FaultKind::kIntermittent);
  inter.duration_s = 0.1;
  inter.period_s = 0.002;  // 20 periods, out for 5
  inter.duty = 0.25;
  FaultInjector inj({off, inter}, 2, 1);
  const auto out = run(inj, 1200);
  EXPECT_TRUE(std::isnan(out[150].speed_hz));
  EXPECT_FALSE(std::isnan(out[250].speed_hz));
  int dropped = 0;
  for (long k = 100; k < 1100; ++k)
    dropped += out[static_cast<std::size_t>(k)].displacement_m[0] == 0.0;
  EXPECT_NEAR(dropped, 250, 5);                // 50 cycles x 5 periods
  EXPECT_EQ(out[100].displacement_m[0], 0.0);  // out at the start of each cycle
  EXPECT_EQ(out[110].displacement_m[0], healthy(110).displacement_m[0]);
}

// The sim rig with model A: what the coils get and what the rotor does.
plant::PointMassParams free_rotor() {
  plant::PointMassParams p;
  p.k_x_N_m = 0.0;
  p.gravity_m_s2 = 0.0;
  p.touchdown.clearance_m = 1.0;
  p.noise = {0.0, 0.0};
  return p;
}

TEST(FaultInjector, DeadAmplifierAndSaturationShowInTheCoilCurrent) {
  FaultSpec dead = sensor_fault(FaultComponent::kAmplifier, FaultKind::kOff, 0);
  FaultSpec sat = sensor_fault(FaultComponent::kAmplifier, FaultKind::kSaturation, 1);
  sat.limit_A = 0.5;
  FaultInjector inj({dead, sat}, 2, 1);
  auto plant = std::make_unique<plant::PointMassPlant>(free_rotor(), 1);
  const plant::PointMassPlant& p = *plant;
  SimRig sim(std::move(plant), kTs);
  FaultRig rig(sim, inj, nullptr);
  RigCommand cmd;
  cmd.coils_on = true;
  cmd.current_ref_A = {2.0, 2.0, 0.0, 0.0};
  RigSample sample;
  auto run_to = [&](long n) {
    for (long k = 0; k < n; ++k) {
      (void)rig.read(sample);
      (void)rig.write(cmd);
    }
  };
  run_to(100);  // healthy: the lag (0.27 ms) has long settled on 2 A
  EXPECT_NEAR(p.state()(4), 2.0, 1e-6);
  EXPECT_NEAR(p.state()(5), 2.0, 1e-6);
  run_to(100);  // in the fault
  EXPECT_NEAR(p.state()(4), 0.0, 1e-6);
  EXPECT_NEAR(p.state()(5), 0.5, 1e-6);
  EXPECT_EQ(sim.applied_A()[0], 0.0);
  EXPECT_NEAR(sample.measurement.current_A[1], 0.5, 1e-3);  // the current sensor sees it
  run_to(100);
  EXPECT_NEAR(p.state()(4), 2.0, 1e-6);
}

TEST(FaultInjector, UnbalanceStepAddsItsRotatingForce) {
  // A free rotor (no stiffness, no gravity, no coil current) at 200 Hz: its velocity after
  // the step changes by the added unbalance's impulse, e Omega^2 integrated over the period.
  FaultSpec step;
  step.component = FaultComponent::kUnbalance;
  step.kind = FaultKind::kStep;
  step.t_s = 0.0;
  step.eccentricity_m = 10e-6;
  step.phase_rad = 0.0;
  plant::PointMassParams params = free_rotor();
  auto faulty = std::make_unique<plant::PointMassPlant>(params, 1);
  auto clean = std::make_unique<plant::PointMassPlant>(params, 1);
  const plant::PointMassPlant& pf = *faulty;
  const plant::PointMassPlant& pc = *clean;
  FaultInjector inj({step}, 2, 1);
  plant::PointMassPlant& stepped = *faulty;
  SimRig sim_f(std::move(faulty), kTs);
  FaultRig rig_f(sim_f, inj, &stepped);
  SimRig rig_c(std::move(clean), kTs);
  RigCommand cmd;
  cmd.speed_setpoint_hz = 200.0;
  RigSample s;
  const long n = 50;
  for (long k = 0; k < n; ++k) {
    (void)rig_f.read(s);
    (void)rig_f.write(cmd);
    (void)rig_c.read(s);
    (void)rig_c.write(cmd);
  }
  const double omega = 2.0 * std::numbers::pi * 200.0;
  const double t = static_cast<double>(n) * kTs;
  // v_x = e Omega sin(Omega t), v_y = e Omega (1 - cos(Omega t)) from the start at angle 0.
  const double e = step.eccentricity_m;
  EXPECT_NEAR(pf.state()(2) - pc.state()(2), e * omega * std::sin(omega * t), 1e-3 * e * omega);
  EXPECT_NEAR(pf.state()(3) - pc.state()(3), e * omega * (1.0 - std::cos(omega * t)),
              1e-3 * e * omega);
}

TEST(FaultInjector, LoopFaultsAreReportedAndSpunInRealTime) {
  FaultSpec overrun;
  overrun.component = FaultComponent::kLoop;
  overrun.kind = FaultKind::kOverrun;
  overrun.t_s = 0.0;
  overrun.duration_s = 0.0005;
  overrun.extra_s = 2e-3;
  FaultSpec stall = overrun;
  stall.kind = FaultKind::kStall;
  stall.t_s = 0.001;
  stall.duration_s = 0.01;
  FaultInjector inj({overrun, stall}, 2, 1);
  inj.begin_period(0.0);
  EXPECT_DOUBLE_EQ(inj.loop_extra_s(), 2e-3);
  EXPECT_FALSE(inj.loop_stalled());
  inj.begin_period(0.002);
  EXPECT_DOUBLE_EQ(inj.loop_extra_s(), 0.0);
  EXPECT_TRUE(inj.loop_stalled());

  // With spin_for_loop_faults the rig's read really takes the extra time.
  FaultInjector spun({overrun}, 2, 1);
  SimRig sim(std::make_unique<plant::PointMassPlant>(free_rotor(), 1), kTs);
  FaultRig rig(sim, spun, nullptr, FaultRigConfig{.spin_for_loop_faults = true});
  RigSample s;
  timespec a{}, b{};
  clock_gettime(CLOCK_MONOTONIC, &a);
  (void)rig.read(s);
  clock_gettime(CLOCK_MONOTONIC, &b);
  const double took =
      static_cast<double>(b.tv_sec - a.tv_sec) + static_cast<double>(b.tv_nsec - a.tv_nsec) * 1e-9;
  EXPECT_GE(took, 2e-3);
}

TEST(FaultInjector, RefusesKindsThatDoNotApply) {
  FaultSpec f = sensor_fault(FaultComponent::kAmplifier, FaultKind::kStuck);
  EXPECT_FALSE(fault_problem(f, 2).empty());
  f = sensor_fault(FaultComponent::kDisplacementSensor, FaultKind::kOff, 2);
  EXPECT_FALSE(fault_problem(f, 2).empty());  // axis 2 of a 2-axis plant
  f = sensor_fault(FaultComponent::kUnbalance, FaultKind::kStep);
  EXPECT_FALSE(fault_problem(f, 2).empty());  // no eccentricity
  EXPECT_THROW(FaultInjector({f}, 2, 1), std::invalid_argument);
}

}  // namespace
}  // namespace ambd::daemon

namespace ambd::daemon {
namespace {

TEST(FaultInjector, EveryKindIsRealTimeSafe) {
  // One fault of every applicable kind, all active: begin_period, corrupt and
  // corrupt_command over 1e5 periods allocate nothing.
  std::vector<FaultSpec> all;
  for (FaultKind k : {FaultKind::kOff, FaultKind::kStuck, FaultKind::kGarbage, FaultKind::kNoise,
                      FaultKind::kDelayed, FaultKind::kIntermittent}) {
    FaultSpec f = sensor_fault(FaultComponent::kDisplacementSensor, k);
    f.t_s = 0.0;
    f.sigma = 1e-6;
    f.value = 1e-3;
    f.delay_samples = 100;
    all.push_back(f);
  }
  for (FaultKind k : {FaultKind::kOff, FaultKind::kSaturation, FaultKind::kIntermittent}) {
    FaultSpec f = sensor_fault(FaultComponent::kAmplifier, k, 1);
    f.t_s = 0.0;
    f.limit_A = 0.1;
    all.push_back(f);
  }
  FaultSpec u;
  u.component = FaultComponent::kUnbalance;
  u.kind = FaultKind::kStep;
  u.eccentricity_m = 1e-6;
  all.push_back(u);
  FaultInjector inj(all, 2, 1);
  control::Measurement m;
  control::AxisArray cmd{};
  const test::AllocationCounter counter;
  for (long k = 0; k < 100000; ++k) {
    inj.begin_period(static_cast<double>(k) * kTs);
    m = healthy(k);
    inj.corrupt(m);
    cmd = {1.0, 1.0, 0.0, 0.0};
    inj.corrupt_command(cmd);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(counter.deallocations(), 0u);

  // The same faults through a FaultRig around the sim rig: its read and write allocate nothing.
  FaultInjector rig_faults(all, 2, 1);
  auto plant = std::make_unique<plant::PointMassPlant>(free_rotor(), 1);
  plant::PointMassPlant& rotor = *plant;
  SimRig sim(std::move(plant), kTs);
  FaultRig rig(sim, rig_faults, &rotor);
  RigSample sample;
  RigCommand command;
  command.coils_on = true;
  const test::AllocationCounter rig_counter;
  for (long k = 0; k < 10000; ++k) {
    (void)rig.read(sample);
    (void)rig.write(command);
  }
  EXPECT_EQ(rig_counter.allocations(), 0u);
  EXPECT_EQ(rig_counter.deallocations(), 0u);
}

// A rig as hardware would be, not the sim rig: a fixed healthy sample, the last command it was
// given, and its own clock, one period per write.
class BenchRig final : public Rig {
 public:
  [[nodiscard]] std::size_t axes() const noexcept override { return 2; }
  RigStatus read(RigSample& s) noexcept override {
    s.seq = ++seq_;
    s.measurement.displacement_m = {10e-6, -20e-6, 0.0, 0.0};
    s.measurement.current_A = {0.5, 0.25, 0.0, 0.0};
    s.measurement.speed_hz = 50.0;
    return RigStatus::kOk;
  }
  RigStatus write(const RigCommand& c) noexcept override {
    last = c;
    ++writes_;
    return RigStatus::kOk;
  }
  [[nodiscard]] RigHealth health() const noexcept override { return {}; }
  [[nodiscard]] const char* backend() const noexcept override { return "bench"; }
  [[nodiscard]] double time_s() const noexcept override {
    return static_cast<double>(writes_) * kTs;
  }

  RigCommand last{};

 private:
  std::uint64_t seq_ = 0;
  long writes_ = 0;
};

TEST(FaultRig, CorruptsAnyRigsSampleAndCommandOnItsClockOnlyWhileActive) {
  FaultSpec dead_y_probe = sensor_fault(FaultComponent::kDisplacementSensor, FaultKind::kOff, 1);
  FaultSpec clipped_x = sensor_fault(FaultComponent::kAmplifier, FaultKind::kSaturation, 0);
  clipped_x.limit_A = 0.5;
  FaultInjector injector({dead_y_probe, clipped_x}, 2, 1);
  BenchRig inner;
  FaultRig rig(inner, injector, nullptr);
  EXPECT_STREQ(rig.backend(), "bench");
  RigCommand cmd;
  cmd.coils_on = true;
  cmd.current_ref_A = {2.0, -2.0, 0.0, 0.0};
  RigSample s;
  for (long k = 0; k < 300; ++k) {
    ASSERT_EQ(rig.read(s), RigStatus::kOk);
    EXPECT_EQ(s.measurement.displacement_m[1], in_fault(k) ? 0.0 : -20e-6) << k;
    EXPECT_EQ(s.measurement.displacement_m[0], 10e-6) << k;  // the other axis
    ASSERT_EQ(rig.write(cmd), RigStatus::kOk);
    EXPECT_EQ(inner.last.current_ref_A[0], in_fault(k) ? 0.5 : 2.0) << k;
    EXPECT_EQ(inner.last.current_ref_A[1], -2.0) << k;
    EXPECT_TRUE(inner.last.coils_on);
  }
}

TEST(FaultRig, RefusesAnUnbalanceFaultWithoutARotorToTakeIt) {
  FaultSpec step;
  step.component = FaultComponent::kUnbalance;
  step.kind = FaultKind::kStep;
  step.eccentricity_m = 1e-6;
  FaultInjector injector({step}, 2, 1);
  BenchRig inner;
  EXPECT_THROW(FaultRig(inner, injector, nullptr), std::invalid_argument);
  FaultInjector other_axes({}, 4, 1);
  EXPECT_THROW(FaultRig(inner, other_axes, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace ambd::daemon
