// The decoupled controller's period (observer, LQR, inverse, amplifier inverse, shadow PID,
// the NaN and determinant guards) stepped 10^5 times in closed loop with model B under the
// allocation counter: not one heap allocation or release.
#include <cmath>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control/controllers/decoupled_lqr_controller.hpp"
#include "control/design/decoupled_lqr_design.hpp"
#include "control/plant/model_b.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;

PidGains paper_b_pid() {
  PidGains g;
  g.kp_A_per_m = 3285.714285714286;
  g.ti_s = 142.85714285714286;
  g.td_s = 0.0037;
  g.tf_s = 0.00026;
  g.output_limit_A = 2.0;
  return g;
}

TEST(RealtimeAllocation, DecoupledLqrStepDoesNotAllocate) {
  for (LqrForm form : {LqrForm::kDiscrete, LqrForm::kContinuous}) {
    DecoupledLqrParams p;
    p.form = form;
    p.disturbance_bandwidth_rad_s = 300.0;
    DecoupledLqrController dec =
        make_decoupled_lqr_controller(p, paper_b_pid(), {0.0, 0.17, 0.0, 0.0}, kTs);
    Controller& controller = dec;
    plant::ModelBParams mp;
    mp.noise = {0.05e-6, 2e-3};
    plant::ModelBPlant plant(mp, 3);
    ASSERT_TRUE(plant.place_rotor_in_equilibrium(0.0, 0.0));
    AxisArray out{};
    AxisArray applied{plant.state()(2), plant.state()(5), 0.0, 0.0};
    double sum = 0.0;
    std::uint64_t guarded = 0;

    const test::AllocationCounter counter;
    for (int k = 0; k < 100000; ++k) {
      Measurement m = plant.sample();
      if (k % 9973 == 5000) m.displacement_m[0] = std::nan("");  // NaN guard
      if (k % 9973 == 7000) m.displacement_m[1] = 0.5e-3;        // corrupt: the determinant guard
      const AxisArray ref{(k / 5000) % 2 == 1 ? 20e-6 : 0.0, 0.0, 0.0, 0.0};
      controller.step(m, ref, out);
      plant.step(kTs, applied);
      applied = out;
      sum += out[0] + out[1];
      guarded += dec.health().determinant_guarded ? 1 : 0;
      if (k == 60000) {
        controller.reset();
        ASSERT_TRUE(plant.place_rotor_in_equilibrium(0.0, 0.0));
      }
    }
    EXPECT_EQ(counter.allocations(), 0u);
    EXPECT_EQ(counter.deallocations(), 0u);
    EXPECT_TRUE(std::isfinite(sum));
    EXPECT_GT(guarded, 0u);
    EXPECT_TRUE(plant.finite());
  }
}

}  // namespace
}  // namespace ambd::control
