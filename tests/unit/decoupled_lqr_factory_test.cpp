// The "decoupled_lqr" controller kind through the controller factory: the shipped file, its
// nominal model from a plant parameter file, and the checks of its keys.
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "control/controllers/decoupled_lqr_controller.hpp"
#include "daemon/config/controller_factory.hpp"
#include "tests/repo_path.hpp"

namespace ambd::config {
namespace {

std::string shipped() {
  std::ifstream in(ambd::test::repo_path("config/controllers/decoupled_lqr_paper_b.json"));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Text parsed as if it were a file in config/controllers/, as the shipped one it starts from is:
// its "plant_params" path resolves against that folder.
std::unique_ptr<control::Controller> make(const std::string& text, std::size_t axes = 2) {
  const JsonSource src = parse_json(text, ambd::test::repo_path("config/controllers/c.json"));
  ObjectReader root(src, src.root, "");
  auto c = make_controller(root, axes, 1e-4);
  root.finish();
  return c;
}

std::string error_of(const std::string& text, std::size_t axes = 2) {
  try {
    (void)make(text, axes);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string edited(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = nlohmann::json::parse(shipped());
  edit(j);
  return j.dump(2);
}

TEST(DecoupledLqrFactory, ShippedFileBuildsThePaperDesignOnTheNominalModel) {
  auto c = make(shipped());
  auto* d = dynamic_cast<control::DecoupledLqrController*>(c.get());
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->axes(), 2u);
  EXPECT_EQ(d->params().form, control::LqrForm::kDiscrete);
  EXPECT_EQ(d->params().delay_samples, 1);
  EXPECT_DOUBLE_EQ(d->params().q[0], 8e11);
  EXPECT_DOUBLE_EQ(d->params().r[1], 1.0);
  EXPECT_DOUBLE_EQ(d->params().output_limit_A, 2.0);
  // config/plants/paper_b.json: paper B's Table 1, 20 kg.
  EXPECT_DOUBLE_EQ(d->params().nominal.turns, 120.0);
  EXPECT_DOUBLE_EQ(d->params().nominal.rotor_mass_kg, 20.0);
  EXPECT_DOUBLE_EQ(d->fallback().axis(0).gains().kp_A_per_m, 3285.714285714286);
  EXPECT_DOUBLE_EQ(d->fallback().bias_A()[1], 0.17);
}

TEST(DecoupledLqrFactory, NominalOverridesAndOptionalKeys) {
  auto c = make(edited([](nlohmann::json& j) {
    j["decoupled_lqr"]["overrides"] = {{"m", 18.0}};
    j["decoupled_lqr"]["form"] = "continuous";
    j["decoupled_lqr"]["observer"]["disturbance_bandwidth_rad_s"] = 300;
    j["decoupled_lqr"].erase("output_limit_A");
  }));
  auto* d = dynamic_cast<control::DecoupledLqrController*>(c.get());
  ASSERT_NE(d, nullptr);
  EXPECT_DOUBLE_EQ(d->params().nominal.rotor_mass_kg, 18.0);
  EXPECT_EQ(d->params().form, control::LqrForm::kContinuous);
  EXPECT_DOUBLE_EQ(d->params().disturbance_bandwidth_rad_s, 300.0);
  EXPECT_DOUBLE_EQ(d->params().output_limit_A, 2.0);  // the file's current_limit
}

TEST(DecoupledLqrFactory, BadKeysAreRejectedWithTheirPlace) {
  EXPECT_NE(error_of(edited([](nlohmann::json& j) {
              j["decoupled_lqr"]["qq"] = 1;
            })).find("/decoupled_lqr/qq: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) {
              j["decoupled_lqr"]["q"] = {1, 2, 3};
            })).find("/decoupled_lqr/q"),
            std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) {
              j["decoupled_lqr"]["r"] = {1, 0};
            })).find("/decoupled_lqr/r/1"),
            std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) {
              j["decoupled_lqr"]["overrides"] = {{"nope", 1}};
            })).find("nope"),
            std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) {
              j["decoupled_lqr"]["plant_params"] = "../plants/paper_a.json";
            })).find("not model \"B\""),
            std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) {
              j["decoupled_lqr"]["observer"]["current_correction"] = 2;
            })).find("current_correction"),
            std::string::npos);
  EXPECT_NE(error_of(shipped(), 4).find("two axes"), std::string::npos);
  EXPECT_NE(error_of(edited([](nlohmann::json& j) { j.erase("pid"); })).find("pid"),
            std::string::npos);
}

}  // namespace
}  // namespace ambd::config
