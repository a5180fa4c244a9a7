// Plant::step, sample and signals do not allocate (tests/unit/allocation_counter.hpp).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control/plant/model_b.hpp"
#include "control/plant/point_mass_plant.hpp"
#include "control/plant/rigid_rotor_plant.hpp"

namespace ambd::plant {
namespace {

// Runs 1e5 control periods with every feature active (speed changing across the exact
// steps' speed grid, unbalance, runout, noise, contact on the ring, saturating currents) and
// counts allocations in the hot calls.
std::size_t allocations_in_loop(Plant& p) {
  std::vector<double> signals(p.signal_names().size());
  const test::AllocationCounter counter;
  double sink = 0.0;
  for (int k = 0; k < 100000; ++k) {
    p.set_speed_hz(150.0 + 50.0 * std::sin(2e-4 * k));
    const double ref = 6.0 * std::sin(1e-3 * k);  // beyond the 4 A limit, lifts and drops
    p.step(1e-4, {ref, ref, -ref, ref});
    const control::Measurement m = p.sample();
    p.signals(signals);
    sink += m.displacement_m[0] + signals[0] + (p.finite() ? 0.0 : 1.0) + p.touchdowns();
  }
  const std::size_t allocations = counter.allocations();
  EXPECT_TRUE(std::isfinite(sink));
  return allocations;
}

TEST(PlantNoAllocation, ModelAStepSampleSignals) {
  PointMassParams params;
  params.unbalance_eccentricity_m = 1.33e-6;
  params.runout = {{1, 0.2e-6, 0.0}, {3, 0.157e-6, 0.0}, {5, 0.09e-6, 0.0}};
  params.noise = {5e-8, 2e-3};
  PointMassPlant p(params, 3);
  p.place_rotor(0.0, 0.0);  // armed: it will land and count
  EXPECT_EQ(allocations_in_loop(p), 0u);
  EXPECT_GT(p.touchdowns(), 0);  // the loop did exercise the contact
}

TEST(PlantNoAllocation, ModelCStepSampleSignals) {
  RigidRotorParams params;
  params.unbalance_eccentricity_m = 1.33e-6;
  params.couple_eccentricity_m = 0.5e-6;
  params.runout = {{1, 0.2e-6, 0.0}, {3, 0.157e-6, 0.0}, {5, 0.09e-6, 0.0}};
  params.noise = {5e-8, 2e-3};
  RigidRotorPlant p(params, 3);
  p.place_rotor(Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero());
  EXPECT_EQ(allocations_in_loop(p), 0u);
  EXPECT_GT(p.touchdowns(), 0);
}

TEST(PlantNoAllocation, ModelBStepSampleSignals) {
  // Model B evaluates the nonlinear bearing force (eqs 3-6) at every RK4 stage.
  ModelBParams params;
  params.unbalance_eccentricity_m = 1.33e-6;
  params.runout = {{1, 0.2e-6, 0.0}, {3, 0.157e-6, 0.0}, {5, 0.09e-6, 0.0}};
  params.noise = {5e-8, 2e-3};
  ModelBPlant p(params, 3);
  p.place_rotor(0.0, 0.0);
  EXPECT_EQ(allocations_in_loop(p), 0u);
  EXPECT_GT(p.touchdowns(), 0);
}

}  // namespace
}  // namespace ambd::plant
