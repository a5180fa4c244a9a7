// The "supervisor" config section: defaults, every key, the theta schedule inline or from a
// file, and errors that name the file, line and key.
#include "daemon/config/supervisor_config.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "daemon/config/json_reader.hpp"
#include "supervisor/supervisor.hpp"
#include "tests/repo_path.hpp"

namespace ambd::config {
namespace {

supervisor::SupervisorConfig read(const std::string& text, std::size_t axes = 2,
                                  double clearance_m = 250e-6) {
  const JsonSource src = parse_json(text, "s.json");
  ObjectReader r(src, src.root, "");
  auto c = read_supervisor_config(r, axes, clearance_m);
  r.finish();
  return c;
}

std::string error_of(const std::string& text) {
  try {
    (void)read(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SupervisorConfigReader, AnEmptySectionGivesTheDefaults) {
  const auto c = read("{}", 4, 1e-4);
  const supervisor::SupervisorConfig d;
  EXPECT_EQ(c.axes, 4u);
  EXPECT_EQ(c.min_clearance_m, 1e-4);
  EXPECT_EQ(c.zones.ab, 0.3);
  EXPECT_EQ(c.zones.bc, 0.4);
  EXPECT_EQ(c.zones.cd, 0.5);
  EXPECT_EQ(c.zone_d_dwell_s, d.zone_d_dwell_s);
  EXPECT_EQ(c.levitation.ramp_s, d.levitation.ramp_s);
  EXPECT_EQ(c.land_ramp_s, d.land_ramp_s);
  EXPECT_EQ(c.retry.policy, supervisor::RetryPolicy::kOperator);
  EXPECT_TRUE(c.compensation.theta_schedule.empty());
  EXPECT_EQ(c.speed.max_accel_hz_per_s, d.speed.max_accel_hz_per_s);
}

TEST(SupervisorConfigReader, ReadsEveryKey) {
  const auto c = read(R"({
    "description": "test",
    "min_clearance_m": 2e-4,
    "zones": {"ab": 0.25, "bc": 0.35, "cd": 0.45, "peak_window_s": 0.03, "d_dwell_s": 0.2},
    "bad_sample_dwell_s": 0.001,
    "saturation_dwell_s": 0.5,
    "overrun_streak_limit": 25,
    "alarm_clear_s": 0.2,
    "levitation": {"ramp_s": 0.5, "timeout_s": 1.0, "settle_s": 0.1, "centred_fraction": 0.05,
                   "touchdown_max_fraction": 1.2},
    "landing": {"ramp_s": 0.4},
    "compensation": {"parts": {"notch": true, "repetitive": false, "stiffness": true},
                     "fade_s": 0.01, "speed_loss_dwell_s": 0.002,
                     "theta_schedule": [{"speed_hz": 50, "theta_deg": -140},
                                        {"speed_hz": 400, "theta_rad": 0.1}]},
    "retry": {"policy": "speed_band", "band_hz": 20, "delay_s": 2, "max_retries": 5},
    "speed": {"max_hz": 300, "max_accel_hz_per_s": 5}
  })");
  EXPECT_EQ(c.min_clearance_m, 2e-4);
  EXPECT_EQ(c.zones.ab, 0.25);
  EXPECT_EQ(c.zones.cd, 0.45);
  EXPECT_EQ(c.zone_peak_window_s, 0.03);
  EXPECT_EQ(c.zone_d_dwell_s, 0.2);
  EXPECT_EQ(c.bad_sample_dwell_s, 0.001);
  EXPECT_EQ(c.saturation_dwell_s, 0.5);
  EXPECT_EQ(c.overrun_streak_limit, 25u);
  EXPECT_EQ(c.alarm_clear_s, 0.2);
  EXPECT_EQ(c.levitation.ramp_s, 0.5);
  EXPECT_EQ(c.levitation.timeout_s, 1.0);
  EXPECT_EQ(c.levitation.settle_s, 0.1);
  EXPECT_EQ(c.levitation.centred_fraction, 0.05);
  EXPECT_EQ(c.levitation.touchdown_max_fraction, 1.2);
  EXPECT_EQ(c.land_ramp_s, 0.4);
  EXPECT_EQ(c.compensation.parts, (supervisor::CompensationParts{true, false, true}));
  EXPECT_EQ(c.compensation.fade_s, 0.01);
  EXPECT_EQ(c.compensation.speed_loss_dwell_s, 0.002);
  ASSERT_EQ(c.compensation.theta_schedule.size(), 2u);
  EXPECT_DOUBLE_EQ(c.compensation.theta_schedule[0].theta_rad, -140.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(c.compensation.theta_schedule[1].theta_rad, 0.1);
  EXPECT_EQ(c.retry.policy, supervisor::RetryPolicy::kSpeedBand);
  EXPECT_EQ(c.retry.band_hz, 20.0);
  EXPECT_EQ(c.retry.delay_s, 2.0);
  EXPECT_EQ(c.retry.max_retries, 5u);
  EXPECT_EQ(c.speed.max_hz, 300.0);
  EXPECT_EQ(c.speed.max_accel_hz_per_s, 5.0);
}

TEST(SupervisorConfigReader, ErrorsNameTheLineAndTheKey) {
  std::string msg = error_of("{\n  \"zones\": {\n    \"ab\": 0.3,\n    \"cdd\": 0.5\n  }\n}");
  EXPECT_NE(msg.find("s.json:4: /zones/cdd: unknown key"), std::string::npos) << msg;
  msg = error_of(R"({"zones": {"ab": 0.45}})");
  EXPECT_NE(msg.find("0 < ab < bc < cd"), std::string::npos) << msg;
  msg = error_of(R"({"compensation": {"fade_s": 0.05}})");
  EXPECT_NE(msg.find("/compensation/fade_s"), std::string::npos) << msg;
  msg = error_of(R"({"retry": {"policy": "sometimes"}})");
  EXPECT_NE(msg.find("must be one of \"operator\", \"speed_band\""), std::string::npos) << msg;
  msg = error_of(R"({"compensation": {"theta_schedule": [{"speed_hz": 50, "theta_deg": 1,
                                                           "theta_rad": 0.1}]}})");
  EXPECT_NE(msg.find("exactly one of theta_deg, theta_rad"), std::string::npos) << msg;
  msg = error_of(R"({"compensation": {"theta_schedule": [{"speed_hz": 50, "theta_deg": 1},
                                                          {"speed_hz": 40, "theta_deg": 2}]}})");
  EXPECT_NE(msg.find("/compensation/theta_schedule: point 1: speeds must be strictly ascending"),
            std::string::npos)
      << msg;
  msg = error_of(R"({"overrun_streak_limit": 0})");
  EXPECT_NE(msg.find("/overrun_streak_limit"), std::string::npos) << msg;
}

TEST(SupervisorConfigReader, TheShippedConfigAndScheduleLoad) {
  const JsonSource src = load_json_file(ambd::test::repo_path("config/supervisor/supervisor.json"));
  ObjectReader root(src, src.root, "");
  (void)root.string("description");
  auto section = root.object("supervisor");
  const auto c = read_supervisor_config(section, 2, 250e-6);
  section.finish();
  root.finish();
  EXPECT_GE(c.compensation.theta_schedule.size(), 2u);
  const supervisor::Supervisor sup(c);  // valid as a whole
  EXPECT_EQ(sup.state(), supervisor::State::kIdle);
  EXPECT_TRUE(sup.schedule().covers(200.0));
}

}  // namespace
}  // namespace ambd::config
