// The plant factory: config keys, strictness, overrides, placement and disturbances.
#include "daemon/config/plant_factory.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "control/plant/point_mass_plant.hpp"
#include "control/plant/rigid_rotor_plant.hpp"
#include "tests/repo_path.hpp"

namespace ambd::daemon {
namespace {

using config::ConfigError;
using config::JsonSource;
using config::ObjectReader;

constexpr double kTs = 1e-4;

// Text parsed as if it were a file t.json in config/scenarios/: its relative paths resolve as a
// shipped scenario's do (against its folder).
const std::string kScenarioName = ambd::test::repo_path("config/scenarios/t.json");

// A scenario-like document {"plant": {...}, "disturbances": {...}} built from text.
struct Doc {
  explicit Doc(const std::string& text) : src(config::parse_json(text, kScenarioName)) {}
  std::unique_ptr<plant::Plant> make(std::uint64_t seed = 1) {
    ObjectReader root(src, src.root, "");
    ObjectReader plant_section = root.object("plant");
    std::optional<ObjectReader> dist = root.optional_object("disturbances");
    return make_plant(plant_section, dist ? &*dist : nullptr, seed, kTs);
  }
  JsonSource src;
};

std::string error_of(const std::string& text) {
  try {
    Doc(text).make();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

double largest_real_pole(const plant::Plant& p, double speed_hz = 0.0) {
  const plant::Linearisable* lin = linearisable(p);
  EXPECT_NE(lin, nullptr);
  const Eigen::VectorXcd ev = lin->linearised(speed_hz).a.eigenvalues();
  double best = -1e300;
  for (int i = 0; i < ev.size(); ++i) best = std::max(best, ev(i).real());
  return best;
}

double signal(const plant::Plant& p, std::string_view name) {
  std::vector<double> out(p.signal_names().size());
  p.signals(out);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (p.signal_names()[i] == name) return out[i];
  }
  ADD_FAILURE() << name;
  return 0.0;
}

std::string temp_file(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(PlantFactory, ModelAFromTheDefaultParamsFile) {
  auto p = Doc(R"({"plant": {"model": "A", "params": "../plants/paper_a.json"}})").make();
  ASSERT_EQ(p->axes(), 2U);
  EXPECT_NEAR(largest_real_pole(*p), std::sqrt(2.8e6 / 25.98), 1e-6);
  // Rests on the ring at the file's clearance.
  EXPECT_DOUBLE_EQ(signal(*p, "y_true"), -250e-6);
  auto* a = dynamic_cast<plant::PointMassPlant*>(p.get());
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->sub_steps(), 4);
  EXPECT_EQ(a->params().runout.size(), 3U);
  EXPECT_NEAR(a->params().amplifier.time_constant_s, 1.0 / 3640.0, 1e-15);
}

TEST(PlantFactory, ModelCFromItsParamsFile) {
  auto p = Doc(R"({"plant": {"model": "C", "params": "../plants/paper_a_rotor.json"}})").make();
  ASSERT_EQ(p->axes(), 4U);
  auto* c = dynamic_cast<plant::RigidRotorPlant*>(p.get());
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->params().sensor_offset_m, 0.168);
  EXPECT_EQ(c->params().polar_inertia_kg_m2, 0.84);
  EXPECT_EQ(c->params().bearings[1].k_i_N_A, 416.0);
}

TEST(PlantFactory, OverridesApply) {
  auto p =
      Doc(R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "overrides": {"k_x": 2.24e6, "m": 20}}})")
          .make();
  EXPECT_NEAR(largest_real_pole(*p), std::sqrt(2.24e6 / 20.0), 1e-6);
  auto c =
      Doc(R"({"plant": {"model": "C", "params": "../plants/paper_a_rotor.json", "overrides": {"k_x_B": 1e6, "l_s": 0.2}}})")
          .make();
  auto* rc = dynamic_cast<plant::RigidRotorPlant*>(c.get());
  ASSERT_NE(rc, nullptr);
  EXPECT_EQ(rc->params().bearings[1].k_x_N_m, 1e6);
  EXPECT_EQ(rc->params().bearings[0].k_x_N_m, 2.8e6);
  EXPECT_EQ(rc->params().sensor_offset_m, 0.2);
}

TEST(PlantFactory, UnknownKeysNameKeyAndLine) {
  const std::string plant_key = error_of(
      "{\"plant\": {\n  \"model\": \"A\", \"params\": \"../plants/paper_a.json\",\n  \"modle\": "
      "1\n}}");
  EXPECT_NE(plant_key.find("t.json:3: /plant/modle: unknown key"), std::string::npos) << plant_key;
  const std::string override_key = error_of(
      "{\"plant\": {\"model\": \"A\", \"params\": \"../plants/paper_a.json\",\n \"overrides\": {\n "
      " \"k_x\": 1e6,\n  \"kx\": 2\n}}}");
  EXPECT_NE(override_key.find("t.json:4: /plant/overrides/kx: unknown key"), std::string::npos)
      << override_key;
  // A model C key is unknown to model A.
  EXPECT_NE(
      error_of(
          R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "overrides": {"k_x_A": 1}}})")
          .find("unknown key"),
      std::string::npos);
  const std::string dist_key = error_of(
      "{\"plant\": {\"model\": \"A\", \"params\": \"../plants/paper_a.json\"},\n \"disturbances\": "
      "{\n  \"unbalance\": {\n   "
      "\"couple_eccentricity_m\": 1e-6}}}");
  EXPECT_NE(dist_key.find("t.json:4: /disturbances/unbalance/couple_eccentricity_m: unknown key"),
            std::string::npos)
      << dist_key;
}

TEST(PlantFactory, RangesAreChecked) {
  const std::string msg = error_of(
      R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "overrides": {"m": -1}}})");
  EXPECT_NE(msg.find("/plant/overrides/m: must be > 0"), std::string::npos) << msg;
  EXPECT_NE(
      error_of(R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "sub_steps": 0}})")
          .find("/plant/sub_steps"),
      std::string::npos);
  const std::string gap = error_of(
      R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "overrides": {"contact_rearm_gap": 1e-3}}})");
  EXPECT_NE(gap.find("must be below the clearance"), std::string::npos) << gap;
}

TEST(PlantFactory, IntegrationMethodIsChosenPerPlant) {
  auto exact = Doc(R"({"plant": {"model": "A", "params": "../plants/paper_a.json"}})").make();
  auto rk4 =
      Doc(R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "integration": "rk4"}})")
          .make();
  auto c =
      Doc(R"({"plant": {"model": "C", "params": "../plants/paper_a_rotor.json", "integration": "exact"}})")
          .make();
  EXPECT_EQ(dynamic_cast<plant::PointMassPlant&>(*exact).params().integration,
            plant::Integration::kExactAwayFromRing);
  EXPECT_EQ(dynamic_cast<plant::PointMassPlant&>(*rk4).params().integration,
            plant::Integration::kRk4Only);
  EXPECT_EQ(dynamic_cast<plant::RigidRotorPlant&>(*c).params().integration,
            plant::Integration::kExactAwayFromRing);
  const std::string bad = error_of(
      R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "integration": "euler"}})");
  EXPECT_NE(bad.find("/plant/integration: must be \"exact\" or \"rk4\""), std::string::npos) << bad;
  // Model B is always RK4 (its bearing force is nonlinear): the key is not one of its keys.
  const std::string b = error_of(
      R"({"plant": {"model": "B", "params": "../plants/paper_b.json", "integration": "rk4"}})");
  EXPECT_NE(b.find("/plant/integration: unknown key"), std::string::npos) << b;
}

TEST(PlantFactory, UnknownModelIsRejected) {
  // Model B's own factory tests: plant_model_b_factory_test.cpp.
  EXPECT_NE(error_of(R"({"plant": {"model": "D"}})").find("must be one of"), std::string::npos);
}

TEST(PlantFactory, ParamsFileIsStrict) {
  const std::filesystem::path good = ambd::test::repo_path("config/plants/paper_a.json");
  std::ifstream in(good);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto pos = t.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    t.replace(pos, from.size(), to);
    return t;
  };
  auto plant_with = [](const std::string& path) {
    return R"({"plant": {"model": "A", "params": ")" + path + R"("}})";
  };
  // An absolute path works, and the file is the one read.
  const std::string other_mass = temp_file("mass.json", with("\"value\": 25.98", "\"value\": 10"));
  auto p = Doc(plant_with(other_mass)).make();
  EXPECT_NEAR(largest_real_pole(*p), std::sqrt(2.8e6 / 10.0), 1e-6);

  const std::string bad_unit =
      temp_file("unit.json", with("\"unit\": \"N/m\"", "\"unit\": \"N/mm\""));
  std::string msg = error_of(plant_with(bad_unit));
  EXPECT_NE(msg.find(bad_unit + ":6: /params/k_x/unit: must be \"N/m\""), std::string::npos) << msg;

  const std::string extra =
      temp_file("extra.json", with("\"params\": {", "\"params\": {\n    \"k_y\": {},"));
  msg = error_of(plant_with(extra));
  EXPECT_NE(msg.find(extra + ":5: /params/k_y: unknown key"), std::string::npos) << msg;

  const std::string no_source =
      temp_file("source.json", with("\"source\": \"paper A Table 1\"", "\"source\": \"\""));
  EXPECT_NE(error_of(plant_with(no_source)).find("must say where the value is from"),
            std::string::npos);

  msg = error_of(R"({"plant": {"model": "A", "params": "../plants/paper_a_rotor.json"}})");
  EXPECT_NE(msg.find("this file is for model \"C\""), std::string::npos) << msg;
  EXPECT_NE(error_of(plant_with("/nonexistent/p.json")).find("cannot open"), std::string::npos);
}

TEST(PlantFactory, InitialPlacement) {
  auto p =
      Doc(R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "initial": {"x_m": 1e-5, "y_m": -2e-5}}})")
          .make();
  EXPECT_DOUBLE_EQ(signal(*p, "x_true"), 1e-5);
  EXPECT_DOUBLE_EQ(signal(*p, "y_true"), -2e-5);
  auto q =
      Doc(R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "initial": {"on_touchdown": true}}})")
          .make();
  EXPECT_DOUBLE_EQ(signal(*q, "y_true"), -250e-6);
  auto centred =
      Doc(R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "initial": {"on_touchdown": false}}})")
          .make();
  EXPECT_DOUBLE_EQ(signal(*centred, "y_true"), 0.0);
  EXPECT_NE(
      error_of(
          R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "initial": {"on_touchdown": true, "x_m": 0}}})")
          .find("/plant/initial/on_touchdown"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "initial": {"y_m": -3e-4}}})")
          .find("within the touchdown clearance"),
      std::string::npos);
  auto c =
      Doc(R"({"plant": {"model": "C", "params": "../plants/paper_a_rotor.json", "initial": {"x_m": 0, "slope_x_rad": 1e-4}}})")
          .make();
  EXPECT_NEAR(signal(*c, "xA_true"), 0.168e-4, 1e-15);
  EXPECT_NE(
      error_of(
          R"({"plant": {"model": "C", "params": "../plants/paper_a_rotor.json", "initial": {"slope_y_rad": 3e-3}}})")
          .find("at both rings"),
      std::string::npos);
}

TEST(PlantFactory, DisturbancesReplaceTheFilesValues) {
  Doc doc(R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "initial": {"x_m": 0},
                         "overrides": {"k_x": 0, "g": 0, "clearance": 1}},
              "disturbances": {"unbalance": {"eccentricity_m": 2e-6, "phase_deg": 0},
                               "runout": [{"order": 2, "amplitude_m": 1e-6, "phase_deg": 90}],
                               "noise": {"rms_m": 0, "current_rms_A": 0}}})");
  auto p = doc.make();
  // At angle 0: runout x = 1e-6 sin(90 deg), y = -1e-6 cos(90 deg) = 0; no noise.
  const control::Measurement m0 = p->sample();
  EXPECT_NEAR(m0.displacement_m[0], 1e-6, 1e-18);
  EXPECT_NEAR(m0.displacement_m[1], 0.0, 1e-18);
  EXPECT_EQ(m0.current_A[0], 0.0);
  // Unbalance on a free mass, phase 0: x = e (1 - cos W t), y = e (W t - sin W t).
  const double w = 2.0 * std::numbers::pi * 100.0;
  p->set_speed_hz(100.0);
  for (int k = 0; k < 37; ++k) p->step(kTs, {});
  const double t = 37 * kTs;
  EXPECT_NEAR(signal(*p, "x_true"), 2e-6 * (1.0 - std::cos(w * t)), 1e-10);
  EXPECT_NEAR(signal(*p, "y_true"), 2e-6 * (w * t - std::sin(w * t)), 1e-10);
}

TEST(PlantFactory, NoiseFromTheFileIsSeeded) {
  const std::string text = R"({"plant": {"model": "C", "params": "../plants/paper_a_rotor.json"}})";
  auto a = Doc(text).make(11);
  auto b = Doc(text).make(11);
  auto c = Doc(text).make(12);
  const auto ma = a->sample();
  EXPECT_EQ(ma.displacement_m, b->sample().displacement_m);
  EXPECT_NE(ma.displacement_m, c->sample().displacement_m);
}

TEST(PlantFactory, SubStepsFollowTheControlPeriod) {
  const auto src =
      config::parse_json(R"({"model": "A", "params": "../plants/paper_a.json"})", kScenarioName);
  ObjectReader section(src, src.root, "");
  auto p = make_plant(section, nullptr, 1, 5e-4);
  EXPECT_EQ(dynamic_cast<plant::PointMassPlant&>(*p).sub_steps(), 20);
  auto q = Doc(R"({"plant": {"model": "A", "params": "../plants/paper_a.json", "sub_steps": 7}})")
               .make();
  EXPECT_EQ(dynamic_cast<plant::PointMassPlant&>(*q).sub_steps(), 7);
}

}  // namespace
}  // namespace ambd::daemon
