// `ambd config --effective FILE` and `ambd check-config FILE` on the binary: the effective
// config is valid JSON with every default written out, check-config accepts it, and it loads
// to the same config (its own effective config is itself). Old keys fail naming the new one.
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace ambd::test {
namespace {

class EffectiveConfig : public ::testing::TestWithParam<const char*> {};

TEST_P(EffectiveConfig, FillsEveryDefaultAndLoadsToTheSameConfig) {
  const CliRun first = run_ambd("config --effective " + repo_path(GetParam()));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const nlohmann::json effective = nlohmann::json::parse(first.output);
  // Defaults the shipped file leaves out are written, sections inline.
  EXPECT_EQ(effective["rt"]["allow_non_realtime"], false);
  EXPECT_EQ(effective["computation_delay_samples"], 1);
  EXPECT_EQ(effective["fault_injection"]["enabled"], false);
  EXPECT_EQ(effective["plant"]["sub_steps"], 4);
  ASSERT_TRUE(effective["controller"].is_object());
  ASSERT_TRUE(effective["supervisor"].is_object());
  EXPECT_DOUBLE_EQ(effective["supervisor"]["zones"]["ab"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(effective["supervisor"]["min_clearance_m"].get<double>(), 250e-6);
  EXPECT_DOUBLE_EQ(effective["limiter"]["current_limit_A"].get<double>(), 4.0);

  const auto path = scratch_path("ambd_config_cli", "effective.json");
  std::ofstream(path) << first.output;
  const CliRun check = run_ambd("check-config " + path.string());
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find(": ok (2 axes, 10000 Hz)"), std::string::npos) << check.output;
  const CliRun again = run_ambd("config --effective " + path.string());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(again.output, first.output);
}

INSTANTIATE_TEST_SUITE_P(ShippedConfigs, EffectiveConfig,
                         ::testing::Values("config/ambd.json", "config/ambd_compound.json"));

TEST(ConfigCli, OldKeysFailNamingTheNewOne) {
  nlohmann::json config = read_shipped_json("config/ambd.json");
  config["rt"]["rate_hz"] = 10000;
  const auto path = scratch_path("ambd_config_cli", "old_rate.json");
  write_json_file(path, config);
  for (const std::string command : {"check-config ", "config --effective "}) {
    const CliRun r = run_ambd(command + path.string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("/rt/rate_hz: `rt.rate_hz` is now `control_rate_hz`"),
              std::string::npos)
        << r.output;
  }
}

TEST(ConfigCli, SchemaIsTheCommittedPage) {
  const CliRun r = run_ambd("config --schema --config-dir " + repo_path("config"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(repo_path("docs/config.md"));
  const std::string page((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(r.output, page) << "regenerate: build/ci/ambd config --schema > docs/config.md";
}

}  // namespace
}  // namespace ambd::test
