// Model B through the plant factory: config/plants/paper_b.json, its keys and their checks.
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "control/plant/model_b.hpp"
#include "daemon/config/plant_factory.hpp"
#include "tests/repo_path.hpp"

namespace ambd::daemon {
namespace {

// Text parsed as if it were a file t.json in config/scenarios/: "../plants/paper_b.json" is the
// shipped parameter file.
std::unique_ptr<plant::Plant> make(const std::string& text) {
  const config::JsonSource src =
      config::parse_json(text, ambd::test::repo_path("config/scenarios/t.json"));
  config::ObjectReader root(src, src.root, "");
  config::ObjectReader plant_section = root.object("plant");
  std::optional<config::ObjectReader> dist = root.optional_object("disturbances");
  return make_plant(plant_section, dist ? &*dist : nullptr, 1, 1e-4);
}

std::string error_of(const std::string& text) {
  try {
    make(text);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

double largest_real_pole(const plant::Plant& p) {
  const Eigen::VectorXcd ev = linearisable(p)->linearised(0.0).a.eigenvalues();
  double best = -1e300;
  for (int i = 0; i < ev.size(); ++i) best = std::max(best, ev(i).real());
  return best;
}

TEST(PlantFactoryModelB, FromTheDefaultParamsFile) {
  auto p = make(R"({"plant": {"model": "B", "params": "../plants/paper_b.json"}})");
  ASSERT_EQ(p->axes(), 2U);
  auto* b = dynamic_cast<plant::ModelBPlant*>(p.get());
  ASSERT_NE(b, nullptr);
  const plant::ModelBParams& params = b->params();
  EXPECT_EQ(params.bearing.turns, 120.0);
  EXPECT_EQ(params.bearing.air_gap_m, 0.2e-3);
  EXPECT_EQ(params.bearing.rotor_mass_kg, 20.0);
  EXPECT_EQ(params.touchdown.clearance_m, 1e-4);
  EXPECT_EQ(params.current_limit_A, 2.0);
  EXPECT_EQ(b->sub_steps(), 4);
  // Eq (4) at the origin and eq (7) from the file's values.
  EXPECT_NEAR(b->bearing().coefficients(0.0, 0.0).x.own_current_N_per_A, 1154.5, 0.1);
  EXPECT_NEAR(b->bearing().amplifier().time_constant_s, 0.625e-3, 0.001e-3);
  EXPECT_NEAR(largest_real_pole(*p), std::sqrt(2.565e6 / 20.0), 0.1);
  // Resting on the ring.
  EXPECT_DOUBLE_EQ(b->state()(3), -1e-4);
}

TEST(PlantFactoryModelB, OverridesAndPlacement) {
  auto p = make(
      R"({"plant": {"model": "B", "params": "../plants/paper_b.json", "overrides": {"m": 10, "magnetic_centre_y": 2e-5},
                    "initial": {"x_m": 1e-5, "y_m": -2e-5}}})");
  auto* b = dynamic_cast<plant::ModelBPlant*>(p.get());
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->params().bearing.rotor_mass_kg, 10.0);
  EXPECT_EQ(b->params().bearing.magnetic_centre_y_m, 2e-5);
  EXPECT_EQ(b->state()(0), 1e-5);
  EXPECT_EQ(b->state()(3), -2e-5);
}

TEST(PlantFactoryModelB, AmplifierBandwidthIsNotAKeyOfModelB) {
  // Eq (7) derives the lag from R, L, AMP_KP and i_co: a separate bandwidth would contradict it.
  const std::string msg = error_of(
      R"({"plant": {"model": "B", "params": "../plants/paper_b.json", "overrides": {"amplifier_bandwidth": 3640}}})");
  EXPECT_NE(msg.find("/plant/overrides/amplifier_bandwidth: unknown key"), std::string::npos)
      << msg;
}

TEST(PlantFactoryModelB, NonPhysicalValuesAreRejectedWithTheirPlace) {
  const std::string gap = error_of(
      "{\"plant\": {\"model\": \"B\", \"params\": \"../plants/paper_b.json\",\n \"overrides\": "
      "{\"clearance\": 3e-4}}}");
  EXPECT_NE(gap.find("must be below the air gap"), std::string::npos) << gap;
  EXPECT_NE(gap.find("t.json:"), std::string::npos) << gap;
  const std::string range = error_of(
      R"({"plant": {"model": "B", "params": "../plants/paper_b.json", "overrides": {"X0": -1}}})");
  EXPECT_NE(range.find("/plant/overrides/X0: must be > 0"), std::string::npos) << range;
}

}  // namespace
}  // namespace ambd::daemon
