// The "generalized_notch" controller kind from its config section: what it builds (orders,
// objectives, the design table over speed) and what it refuses, with the reason.
#include <complex>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "control/controllers/generalized_notch_controller.hpp"
#include "daemon/config/controller_factory.hpp"
#include "daemon/config/json_reader.hpp"
#include "tests/repo_path.hpp"

namespace ambd::config {
namespace {

constexpr double kTs = 1e-4;

// Text parsed as if it were a file in config/controllers/: "../plants/*.json" are the shipped
// parameter files.
std::unique_ptr<control::Controller> build(const std::string& text, std::size_t axes) {
  const JsonSource src = parse_json(text, ambd::test::repo_path("config/controllers/gnf.json"));
  ObjectReader r(src, src.root, "");
  auto c = make_controller(r, axes, kTs);
  r.finish();
  return c;
}

std::string error_of(const std::string& text, std::size_t axes = 2) {
  try {
    (void)build(text, axes);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string section(const std::string& design_extra, const std::string& harmonics,
                    const std::string& model = "A") {
  return R"({"kind": "generalized_notch",
    "pid": {"kp_A_per_m": 30000, "ti_s": 0.15, "td_s": 0.0023333, "tf_s": 5e-7,
            "output_limit_A": 4},
    "design_plant": {"plant": {"model": ")" +
         model + R"(", "params": ")" +
         (model == "C" ? "../plants/paper_a_rotor.json" : "../plants/paper_a.json") +
         R"("}, "k_x_N_m": 2.8e6, "k_i_N_A": 416)" + design_extra + R"(},
    "generalized_notch": {"harmonics": )" +
         harmonics + R"(, "speed_grid_hz": {"first": 10, "step": 5, "points": 20}}})";
}

const std::string kHarmonics =
    R"([{"order": 1, "eps_rad_s": 60, "minimise": "force"},
        {"order": 3, "eps_rad_s": 30, "minimise": "current"}])";

TEST(GeneralizedNotchFactory, BuildsTheOrdersObjectivesAndSpeedTable) {
  auto base = build(section("", kHarmonics), 2);
  const auto* c = dynamic_cast<const control::GeneralizedNotchController*>(base.get());
  ASSERT_NE(c, nullptr);
  const control::GeneralizedNotch& g = c->notch();
  ASSERT_EQ(g.orders(), 2u);
  EXPECT_EQ(g.order(1), 3);
  EXPECT_EQ(c->params().objectives[0], control::GnfObjective::kForce);
  EXPECT_EQ(c->params().objectives[1], control::GnfObjective::kCurrent);
  EXPECT_DOUBLE_EQ(c->params().notch.eps_rad_s[1], 30.0);
  EXPECT_EQ(g.table().points(), 20u);
  EXPECT_DOUBLE_EQ(g.table().speed_hz(19), 105.0);
  // Force objective: T ~ 1 / (k_i S_i + k_x S_x) is of order 1 / k_i; x and y decoupled.
  const control::GnfMatrix& t = g.table().at(10, 0);
  EXPECT_GT(std::abs(t[0]), 1e-4);
  EXPECT_LT(std::abs(t[0]), 1e-1);
  EXPECT_EQ(t[1], std::complex<double>(0.0, 0.0));
  EXPECT_NEAR(std::abs(t[control::kMaxAxes + 1] - t[0]), 0.0, 1e-12 * std::abs(t[0]));
}

TEST(GeneralizedNotchFactory, RefusesWhatItCannotUse) {
  EXPECT_NE(error_of(section(R"(, "l_m_m": 0.1, "l_s_m": 0.2)", kHarmonics)).find("4 axes only"),
            std::string::npos);
  EXPECT_NE(error_of(section("", R"([{"order": 1, "eps_rad_s": 900, "minimise": "force"}])"))
                .find("eps_rad_s * dt_s"),
            std::string::npos);
  EXPECT_NE(error_of(section("", R"([{"order": 1, "eps_rad_s": 9, "minimise": "torque"}])"))
                .find("minimise"),
            std::string::npos);
  // Model A has two axes: not a design plant for four.
  EXPECT_NE(error_of(section("", kHarmonics), 4).find("axes"), std::string::npos);
}

}  // namespace
}  // namespace ambd::config
