// The live parameter schema (daemon/config/live_params.hpp) and its validation over the theta
// schedule's speeds (live_param_validation.hpp), on the daemon's compound config.
#include "daemon/config/live_params.hpp"

#include <string>

#include <gtest/gtest.h>

#include "daemon/config/daemon_config.hpp"
#include "daemon/config/live_param_validation.hpp"
#include "supervisor/supervisor.hpp"
#include "tests/repo_path.hpp"

namespace ambd::config {
namespace {

struct Compound {
  daemon::DaemonConfig cfg =
      daemon::load_daemon_config(ambd::test::repo_path("config/ambd_compound.json"));
  supervisor::Supervisor supervisor{cfg.supervisor};
  LiveParams live = live_params_of(*cfg.controller, cfg.loop.limiter, 1.0 / cfg.loop.rate_hz);
  LiveParamValidator validator{*cfg.plant, *cfg.controller, cfg.computation_delay_samples,
                               1.0 / cfg.loop.rate_hz, supervisor.schedule()};
};

const Compound& compound() {
  static const Compound c;
  return c;
}

int status_of(const nlohmann::json& patch, bool levitated = false) {
  try {
    (void)patched(compound().live, patch, levitated);
  } catch (const ParamError& e) {
    return e.status();
  }
  return 200;
}

TEST(LiveParams, TheCompoundControllerOffersItsGainsUnderTheConfigsKeys) {
  const nlohmann::ordered_json j = to_json(compound().live);
  EXPECT_DOUBLE_EQ(j["repetitive"]["gain_A_per_A"].get<double>(), 0.0101);  // compound_paper_a
  EXPECT_TRUE(j["notch"]["theta_override_deg"].is_null());
  EXPECT_EQ(j["limiter"]["current_limit_A"].get<double>(), 4.0);
  for (const auto& entry : schema_json(LiveParamScope::kCompound)) {
    const std::string key = entry["key"];
    EXPECT_TRUE(j[key.substr(0, key.find('.'))].contains(key.substr(key.find('.') + 1))) << key;
  }
  // A plain PID offers no harmonic keys.
  EXPECT_EQ(schema_json(LiveParamScope::kPid).size(), 7u);
}

TEST(LiveParams, BadChangesAreRefusedWithTheirKeyAndStatus) {
  EXPECT_EQ(status_of({{"repetitive", {{"gain_A_per_A", 0.008}}}}), 200);
  EXPECT_EQ(status_of({{"repetitive", {{"gain", 0.008}}}}), 400);            // unknown key
  EXPECT_EQ(status_of({{"rc", {{"gain_A_per_A", 0.008}}}}), 400);            // unknown section
  EXPECT_EQ(status_of({{"repetitive", {{"gain_A_per_A", "0.008"}}}}), 400);  // a string
  EXPECT_EQ(status_of({{"repetitive", {{"gain_A_per_A", nullptr}}}}), 400);  // not nullable
  EXPECT_EQ(status_of({{"repetitive", 0.008}}), 400);
  EXPECT_EQ(status_of(nlohmann::json::array()), 400);
  EXPECT_EQ(status_of({{"repetitive", {{"gain_A_per_A", 1.5}}}}), 422);  // the config's range
  EXPECT_EQ(status_of({{"pid", {{"tf_s", 0.0}, {"td_s", 0.0}}}}), 200);
  // Not live: the limiter may not change while levitated, may when landed.
  EXPECT_EQ(status_of({{"limiter", {{"current_limit_A", 3.0}}}}, true), 422);
  EXPECT_EQ(status_of({{"limiter", {{"current_limit_A", 3.0}}}}, false), 200);
  try {
    (void)patched(compound().live, {{"repetitive", {{"gain_A_per_A", 1.5}}}});
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.key(), "repetitive.gain_A_per_A");
    EXPECT_EQ(e.check(), "range");
    EXPECT_NE(std::string(e.what()).find("[0, 1]"), std::string::npos) << e.what();
  }
}

TEST(LiveParams, ChangedListsOldAndNewAndThePersistedPatchDropsTheOverride) {
  const nlohmann::json patch = {{"repetitive", {{"gain_A_per_A", 0.008}}},
                                {"notch", {{"theta_override_deg", -150.0}}}};
  const LiveParams after = patched(compound().live, patch);
  const nlohmann::ordered_json changed = changed_json(compound().live, after);
  ASSERT_EQ(changed.size(), 2u);
  EXPECT_EQ(changed[0]["key"], "repetitive.gain_A_per_A");
  EXPECT_DOUBLE_EQ(changed[0]["old"].get<double>(), 0.0101);
  EXPECT_DOUBLE_EQ(changed[0]["new"].get<double>(), 0.008);
  EXPECT_TRUE(changed[1]["old"].is_null());
  const nlohmann::json persisted = persisted_patch(patch);
  EXPECT_FALSE(persisted.contains("notch"));
  EXPECT_TRUE(persisted.contains("repetitive"));
}

TEST(LiveParamValidation, AcceptsTheShippedGainsOverTheWholeSchedule) {
  const ParamValidation v = compound().validator.validate(compound().live, 200.0);
  EXPECT_TRUE(v.accepted) << v.summary;
  ASSERT_EQ(v.checks.size(), 11u);  // the present speed and 10 over the schedule
  EXPECT_TRUE(v.checks[0].present);
  EXPECT_DOUBLE_EQ(v.checks[1].speed_hz, 10.0);
  EXPECT_DOUBLE_EQ(v.checks.back().speed_hz, 300.0);
  EXPECT_NE(v.summary.find("stable by"), std::string::npos) << v.summary;
  EXPECT_NE(v.summary.find("at 200 Hz (present)"), std::string::npos) << v.summary;
}

TEST(LiveParamValidation, RefusesAGainAboveTheBoundAndSaysWhere) {
  const LiveParams high = patched(compound().live, {{"repetitive", {{"gain_A_per_A", 0.03}}}});
  const ParamValidation v = compound().validator.validate(high, 200.0);
  EXPECT_FALSE(v.accepted);
  ASSERT_TRUE(v.deciding.has_value());
  EXPECT_TRUE(v.checks[*v.deciding].present);
  EXPECT_EQ(v.checks[*v.deciding].verdict.condition, "(32)");
  EXPECT_NE(v.summary.find("refused at 200 Hz (present)"), std::string::npos) << v.summary;
}

TEST(LiveParamValidation, AThetaOverrideIsCheckedAtThePresentSpeedOnly) {
  // The paper's literal theta without its sign shift is unstable at 200 Hz (the eigenvalues).
  const LiveParams wrong = patched(compound().live, {{"notch", {{"theta_override_deg", -170.0}}}});
  const ParamValidation v = compound().validator.validate(wrong, 200.0);
  EXPECT_FALSE(v.accepted);
  ASSERT_TRUE(v.deciding.has_value());
  EXPECT_EQ(*v.deciding, 0u);
  EXPECT_EQ(v.checks[0].verdict.condition, "eigenvalues");
  for (std::size_t i = 1; i < v.checks.size(); ++i) EXPECT_TRUE(v.checks[i].verdict.accepted);
  EXPECT_NE(v.summary.find("stable at all 10 speeds 10-300 Hz"), std::string::npos) << v.summary;
}

}  // namespace
}  // namespace ambd::config
