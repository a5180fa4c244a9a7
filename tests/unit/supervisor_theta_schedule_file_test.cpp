// The shipped theta schedule is what ambd's own loop analysis gives: theta = -arg S1(j Omega)
// of paper A's sampled PID loop, point by point, and dense enough that the linear
// interpolation between points stays close to the optimum at every speed in between.
#include <cmath>
#include <complex>
#include <numbers>

#include <gtest/gtest.h>

#include "control/design/loop_analysis.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/plant_factory.hpp"
#include "daemon/config/supervisor_config.hpp"
#include "daemon/sim/scenario.hpp"
#include "supervisor/theta_schedule.hpp"
#include "tests/repo_path.hpp"

namespace ambd {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// arg S1(j 2 pi f) [deg], S1 = 1 / (1 + L) of the scenario's sampled loop on axis 0.
class NotchSensitivity {
 public:
  NotchSensitivity()
      : scenario_(
            sim::load_scenario(ambd::test::repo_path("config/scenarios/levitation_pid.json"))) {}
  double arg_deg(double speed_hz) const {
    const auto* lin = daemon::linearisable(*scenario_.plant);
    const auto* ctrl =
        dynamic_cast<const control::LinearisableController*>(scenario_.controller.get());
    control::SampledAxisLoop loop(
        lin->linearised(speed_hz), 0, [ctrl](double w) { return ctrl->axis_response(0, w); },
        scenario_.control_period_s(), scenario_.computation_delay_samples);
    const std::complex<double> s1 = 1.0 / (1.0 + loop(2.0 * std::numbers::pi * speed_hz));
    return std::arg(s1) * kRadToDeg;
  }

 private:
  sim::Scenario scenario_;
};

std::vector<supervisor::SchedulePoint> shipped_schedule() {
  const config::JsonSource src = config::load_json_file(
      ambd::test::repo_path("config/supervisor/theta_schedule_paper_a_notch.json"));
  config::ObjectReader root(src, src.root, "");
  (void)root.string("description");
  (void)root.string("source");
  auto points = config::read_theta_schedule(root.array("points"));
  root.finish();
  return points;
}

TEST(SupervisorThetaScheduleFile, EveryPointIsMinusArgS1OfThePaperAPidLoop) {
  const NotchSensitivity s1;
  const auto points = shipped_schedule();
  ASSERT_GE(points.size(), 10u);
  for (const auto& p : points) {
    EXPECT_NEAR(p.theta_rad * kRadToDeg, -s1.arg_deg(p.speed_hz), 0.006) << p.speed_hz;
  }
}

TEST(SupervisorThetaScheduleFile, InterpolationStaysNearTheOptimumBetweenPoints) {
  const NotchSensitivity s1;
  const auto points = shipped_schedule();
  const supervisor::ThetaSchedule schedule(points);
  double worst_deg = 0.0;
  for (double f = points.front().speed_hz; f <= points.back().speed_hz; f += 1.0) {
    const double margin = std::abs(s1.arg_deg(f) + *schedule.theta_at(f) * kRadToDeg);
    worst_deg = std::max(worst_deg, margin);
  }
  // Far inside the 90 deg stability limit; the first-order rate eps |S1| cos(margin) loses
  // under 0.02 % at this margin.
  EXPECT_LT(worst_deg, 1.0);
}

}  // namespace
}  // namespace ambd
