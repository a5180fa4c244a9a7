#include "daemon/config/generalized_notch_factory.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/controllers/generalized_notch.hpp"
#include "control/controllers/generalized_notch_controller.hpp"
#include "control/controllers/pid_controller.hpp"
#include "control/controllers/runout_calibration.hpp"
#include "control/design/generalized_notch_design.hpp"
#include "control/plant/linear_model.hpp"
#include "daemon/config/plant_factory.hpp"
#include "daemon/config/runout_table_json.hpp"

namespace ambd::config {
namespace {

control::GnfObjective read_objective(ObjectReader& r) {
  const std::string m = r.choice("minimise", {"current", "force", "displacement"});
  if (m == "force") return control::GnfObjective::kForce;
  if (m == "displacement") return control::GnfObjective::kDisplacement;
  return control::GnfObjective::kCurrent;
}

}  // namespace

std::unique_ptr<control::Controller> make_generalized_notch(ObjectReader& section,
                                                            const control::PidGains& pid,
                                                            const control::AxisArray& bias_A,
                                                            std::size_t axes, double dt_s) {
  if (axes != 2 && axes != 4) {
    section.fail("kind", "generalized_notch needs bearing planes of x/y axes (2 or 4 axes), got " +
                             std::to_string(axes));
  }
  control::GeneralizedNotchControllerParams p;
  p.axes = axes;
  p.dt_s = dt_s;
  p.pid = pid;
  p.bias_A = bias_A;

  control::GnfDesignSettings design;
  design.ts_s = dt_s;
  auto dp = section.object("design_plant");
  p.k_x_N_m = dp.number("k_x_N_m", Range{0.0, 1e10});
  p.k_i_N_A = dp.number("k_i_N_A", Range{1e-3, 1e6});
  design.delay_samples = static_cast<int>(dp.integer("computation_delay_samples", 1, 0, 16));
  if (dp.has("l_m_m") || dp.has("l_s_m")) {
    if (axes != 4) dp.fail("l_m_m", "bearing and sensor planes apply to 4 axes only");
    const double l_m = dp.number("l_m_m", kPositive);
    const double l_s = dp.number("l_s_m", kPositive);
    p.bearing_mix_own = 0.5 * (1.0 + l_m / l_s);
    p.bearing_mix_other = 0.5 * (1.0 - l_m / l_s);
  }
  design.k_x_N_m = p.k_x_N_m;
  design.k_i_N_A = p.k_i_N_A;
  design.bearing_mix_own = p.bearing_mix_own;
  design.bearing_mix_other = p.bearing_mix_other;
  auto plant_section = dp.object("plant");
  const std::unique_ptr<plant::Plant> model = daemon::make_plant(plant_section, nullptr, 1, dt_s);
  const plant::Linearisable* linear = daemon::linearisable(*model);
  if (linear == nullptr || model->axes() != axes) {
    dp.fail("plant",
            "must be a linearisable plant with the controller's " + std::to_string(axes) + " axes");
  }
  dp.finish();

  auto g = section.object("generalized_notch");
  p.notch.axes = axes;
  p.notch.dt_s = dt_s;
  p.notch.orders.clear();
  p.notch.eps_rad_s.clear();
  auto harmonics = g.array("harmonics");
  for (std::size_t k = 0; k < harmonics.size(); ++k) {
    ObjectReader h = harmonics.object(k);
    p.notch.orders.push_back(static_cast<int>(h.integer("order", 1, 32)));
    p.notch.eps_rad_s.push_back(h.number("eps_rad_s", kNonNegative));
    p.objectives.push_back(read_objective(h));
    h.finish();
  }
  if (const std::string_view why = control::generalized_notch_problem(p.notch); !why.empty()) {
    harmonics.fail_here(std::string(why));
  }
  control::GnfSpeedGrid grid;
  if (auto sg = g.optional_object("speed_grid_hz")) {
    grid.first_hz = sg->number("first", grid.first_hz, Range{0.0, 1e4});
    grid.step_hz = sg->number("step", grid.step_hz, Range{0.01, 1e3});
    grid.points =
        static_cast<std::size_t>(sg->integer("points", static_cast<long>(grid.points), 1, 10000));
    sg->finish();
  }
  p.coefficient_limit_A = g.number("coefficient_limit_A", p.coefficient_limit_A, kPositive);
  g.finish();

  p.calibration.dt_s = dt_s;
  std::optional<ObjectReader> runout = read_runout_section(section, p.runout_orders, p.calibration);
  p.min_speed_hz = section.number("min_speed_hz", p.min_speed_hz, Range{0.1, 5000.0});
  p.fallback_on_divergence = section.boolean("fallback_on_divergence", true);
  p.compensating_at_start = section.boolean("compensating_at_start", false);

  std::unique_ptr<control::GeneralizedNotchController> controller;
  try {
    const control::PidController design_pid(axes, pid, dt_s);
    control::GeneralizedNotchTable table = control::design_generalized_notch_table(
        [linear](double speed_hz) { return linear->linearised(speed_hz); }, design_pid, axes,
        design, p.notch.orders, p.objectives, grid);
    controller = std::make_unique<control::GeneralizedNotchController>(p, std::move(table));
  } catch (const std::invalid_argument& e) {
    section.fail_here(std::string("generalized_notch: ") + e.what());
  } catch (const std::domain_error& e) {
    section.fail_here(std::string("generalized_notch: ") + e.what());
  }
  load_configured_runout_table(runout, *controller);
  return controller;
}

}  // namespace ambd::config
