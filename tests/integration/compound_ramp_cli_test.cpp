// Paper A's compound controller on a 50 -> 300 Hz ramp at 20 Hz/s under the supervisor: with
// theta scheduled by the measured speed it compensates all the way up; with theta fixed at
// paper A's -170 deg (+10 deg here) its notch diverges and the supervisor falls back to PID.
// The force harmonics along the ramp come from the window series ramp_000 .. ramp_124 (0.1 s,
// 2 Hz of speed each: a longer window's DFT at the mean speed smears the PID-only reference's
// 3x and 5x chirps and under-reads them by up to 8 dB at 0.5 s). Sensor noise is off in the
// ramp scenarios: in 0.1 s windows it alone reads about -10 dB re 1 N at 3x and 5x. Model C's
// ramp (two bearing planes, modal notch) is the last test.
#include <algorithm>
#include <cstdio>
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

/// Compensating at the end, never fallen back, never touched down.
void expect_compensating_throughout(const json& r) {
  EXPECT_EQ(r["final_state"], "compensating");
  EXPECT_TRUE(r["supervised"]["fallback_t_s"].is_null());
  EXPECT_EQ(r["touchdowns"], 0);
}

std::string ramp_window(int w) {
  char name[16];
  std::snprintf(name, sizeof name, "ramp_%03d", w);
  return name;
}

double force_db(const json& r, const std::string& window, const char* order,
                const char* signal = "f_x") {
  return r["windows"][window]["harmonics_db"][signal][order].get<double>();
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
  // Every 2 Hz step of the ramp: each force harmonic at least 30 dB below PID only when
  // scheduled (issue 3's goal; ambd simulate: 40.3 / 105 / 103 dB at the least, at 51 Hz),
  // within 1 dB of PID only at 1x once fixed theta has fallen back.
  for (int w = 0; w < 125; ++w) {
    const std::string name = ramp_window(w);
    for (const char* o : {"1", "3", "5"}) {
      EXPECT_LT(force_db(scheduled, name, o), force_db(pid, name, o) - 30.0) << name << " " << o;
    }
    EXPECT_NEAR(force_db(fixed, name, "1"), force_db(pid, name, "1"), 1.0) << name;
  }
  EXPECT_NEAR(scheduled["windows"]["ramp_124"]["rotor_hz"].get<double>(), 299.0, 0.5);
}

// With only 1x runout calibrated the repetitive controller carries 3x and 5x: the schedule
// still keeps it stable the whole ramp and 1x meets the goal; 3x and 5x fall short at low speed
// (21.4 / 29.0 dB at 55 Hz, the RC's slow learning there) and recover above it.
TEST(CompoundRamp, RepetitiveControllerAloneOnThreeAndFiveXIsStableAlongTheRamp) {
  const json pid = simulate("paper_a_pid_ramp");
  const json rc = simulate("paper_a_compound_ramp_scheduled_rc");
  expect_compensating_throughout(rc);
  double worst_3x_db = 1e9;
  for (int w = 0; w < 125; ++w) {
    const std::string name = ramp_window(w);
    EXPECT_LT(force_db(rc, name, "1"), force_db(pid, name, "1") - 30.0) << name;
    const double r3 = force_db(pid, name, "3") - force_db(rc, name, "3");
    worst_3x_db = std::min(worst_3x_db, r3);
    // Above 150 Hz (window 50 on) the RC is fast enough for the goal at 3x and 5x.
    if (w >= 50) {
      for (const char* o : {"3", "5"}) {
        EXPECT_LT(force_db(rc, name, o), force_db(pid, name, o) - 30.0) << name << " " << o;
      }
    }
  }
  EXPECT_GT(worst_3x_db, 15.0);
}

// The same ramp with the RC's low-frequency shelf
// (config/controllers/compound_paper_a_rc_boost.json, its own theta schedule): 3x and 5x meet the
// goal from the second window on and 1x all the way; the first window (51 Hz, 1 s after the RC
// started) holds 3x 29.4 dB below PID only (ambd simulate), against 21.4 dB at 55 Hz without the
// shelf. The least 5x is 30.4 dB (55 Hz), 1x 51 dB.
TEST(CompoundRamp, LowBoostedRepetitiveControllerCarriesThreeAndFiveXFromTheSecondWindowOn) {
  const json pid = simulate("paper_a_pid_ramp");
  const json plain = simulate("paper_a_compound_ramp_scheduled_rc");
  const json boost = simulate("paper_a_compound_ramp_scheduled_rc_boost");
  expect_compensating_throughout(boost);
  EXPECT_EQ(boost["supervised"]["worst_zone"], "A");
  double least_boost_3x = 1e9;
  double least_plain_3x = 1e9;
  for (int w = 0; w < 125; ++w) {
    const std::string name = ramp_window(w);
    for (const char* o : {"1", "5"}) {
      EXPECT_LT(force_db(boost, name, o), force_db(pid, name, o) - 30.0) << name << " " << o;
    }
    const double r3 = force_db(pid, name, "3") - force_db(boost, name, "3");
    if (w >= 1) {
      EXPECT_GT(r3, 30.0) << name;
    }
    least_boost_3x = std::min(least_boost_3x, r3);
    least_plain_3x =
        std::min(least_plain_3x, force_db(pid, name, "3") - force_db(plain, name, "3"));
  }
  EXPECT_GT(least_boost_3x, 29.0);
  EXPECT_GT(least_boost_3x, least_plain_3x + 7.0);
}

// At a fixed 200 Hz the shelf costs some of the compound controller's margin (its 3x and 5x learn
// more slowly there, and its 1x tooth forgets faster), not the goal: 79 / 63 / 65 dB below the
// scenario's PID window at 1x / 3x / 5x (compound_paper_a.json: 94 / 70 / 69 dB).
TEST(CompoundRamp, LowBoostedControllerAtTwoHundredHertz) {
  const json r = simulate("paper_a_compound_rc_boost_200hz");
  EXPECT_EQ(r["touchdowns"], 0);
  for (const char* o : {"1", "3", "5"}) {
    EXPECT_GT(force_db(r, "pid", o) - force_db(r, "final", o), 60.0) << o;
  }
  EXPECT_GT(force_db(r, "pid", "1") - force_db(r, "final", "1"), 75.0);
}

// Model C with one notch per rotor mode, both phases scheduled (theta_schedule_model_c_compound,
// 10-240 Hz), 0.1 um couple unbalance exciting the conical loop, 50 -> 230 Hz: it compensates to
// the end; 1x stays at least 30 dB below PID only on every axis in every window (ambd simulate:
// 49.0 dB at the least), and the RC's 3x and 5x meet 30 dB from about 100 Hz on (below that they
// are slow, as on model A).
TEST(CompoundRamp, ModelCWithBothNotchPhasesScheduledCompensatesAlongTheRamp) {
  const json pid = simulate("model_c_pid_ramp");
  const json comp = simulate("model_c_compound_ramp");
  expect_compensating_throughout(comp);
  for (int w = 0; w < 90; ++w) {
    const std::string name = ramp_window(w);
    for (const char* axis : {"f_xA", "f_yA", "f_xB", "f_yB"}) {
      EXPECT_LT(force_db(comp, name, "1", axis), force_db(pid, name, "1", axis) - 30.0)
          << name << " " << axis;
      if (w < 25) continue;  // 3x and 5x from 101 Hz
      for (const char* o : {"3", "5"}) {
        EXPECT_LT(force_db(comp, name, o, axis), force_db(pid, name, o, axis) - 30.0)
            << name << " " << axis << " " << o;
      }
    }
  }
  EXPECT_NEAR(comp["windows"]["ramp_089"]["rotor_hz"].get<double>(), 229.0, 0.5);
}

}  // namespace
}  // namespace ambd::test
