// Paper A's compound controller on a 50 -> 300 Hz ramp at 20 Hz/s under the supervisor: with
// theta scheduled by the measured speed it compensates all the way up; with theta fixed at
// paper A's -170 deg (+10 deg here) its notch diverges and the supervisor falls back to PID.
// The force harmonics along the ramp come from the window series ramp_000 .. ramp_024.
#include <string>

#include <gtest/gtest.h>

#include "cli_run.hpp"

namespace ambd::test {
namespace {

using nlohmann::json;

json simulate(const std::string& name) {
  const auto out = scratch_path("ambd_ramp", name + ".json");
  const CliRun run = run_ambd("simulate " + repo_path("config/scenarios/" + name + ".json") +
                              " --out " + out.string());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  return read_json_file(out);
}

double f1x(const json& r, const std::string& window) {
  return r["windows"][window]["harmonics_db"]["f_x"]["1"].get<double>();
}

TEST(CompoundRamp, ScheduledThetaCompensatesAlongTheRampFixedThetaFallsBack) {
  const json pid = simulate("paper_a_pid_ramp");
  const json scheduled = simulate("paper_a_compound_ramp_scheduled");
  const json fixed = simulate("paper_a_compound_ramp_fixed_theta");
  EXPECT_EQ(pid["final_state"], "levitated");
  EXPECT_EQ(scheduled["final_state"], "compensating");
  EXPECT_TRUE(scheduled["supervised"]["fallback_t_s"].is_null());
  EXPECT_EQ(fixed["final_state"], "fallback");
  EXPECT_FALSE(fixed["supervised"]["fallback_t_s"].is_null());
  for (const json* r : {&pid, &scheduled, &fixed}) {
    EXPECT_EQ((*r)["touchdowns"], 0);
    EXPECT_EQ((*r)["supervised"]["worst_zone"], "A");
  }
  // Every 10 Hz step of the ramp: the 1x force at least 40 dB below PID only when scheduled
  // (ambd simulate: 50 to 75 dB), within 1 dB of PID only once fixed theta has fallen back.
  for (int w = 0; w < 25; ++w) {
    char name[16];
    std::snprintf(name, sizeof name, "ramp_%03d", w);
    EXPECT_LT(f1x(scheduled, name), f1x(pid, name) - 40.0) << name;
    EXPECT_NEAR(f1x(fixed, name), f1x(pid, name), 1.0) << name;
  }
  EXPECT_NEAR(scheduled["windows"]["ramp_024"]["rotor_hz"].get<double>(), 295.0, 0.5);
}

}  // namespace
}  // namespace ambd::test
