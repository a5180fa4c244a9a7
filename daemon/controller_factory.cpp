#include "daemon/controller_factory.hpp"

#include <array>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/decoupled_lqr_controller.hpp"
#include "control/pid.hpp"
#include "control/pid_controller.hpp"
#include "daemon/plant_factory.hpp"
#include "daemon/plant_params.hpp"

namespace ambd::config {
namespace {

control::PidGains read_pid_gains(ObjectReader& r, double control_period_s) {
  control::PidGains g;
  g.kp_A_per_m = r.number("kp_A_per_m", Range{-1e9, 1e9});
  g.ti_s = r.number("ti_s", 0.0, Range{0.0, 1e6});
  g.td_s = r.number("td_s", 0.0, Range{0.0, 10.0});
  g.tf_s = r.number("tf_s", 0.0, Range{0.0, 10.0});
  g.output_limit_A = r.number("output_limit_A", std::numeric_limits<double>::infinity(), kPositive);
  g.discretisation =
      r.choice("discretisation", {"backward_euler", "tustin"}, "backward_euler") == "tustin"
          ? control::PidDiscretisation::kTustin
          : control::PidDiscretisation::kBackwardEuler;
  g.derivative_on = r.choice("derivative_on", {"error", "measurement"}, "error") == "measurement"
                        ? control::DerivativeSource::kMeasurement
                        : control::DerivativeSource::kError;
  if (auto problem = control::pid_gains_problem(g, control_period_s); !problem.empty()) {
    r.fail_here(std::string(problem));
  }
  return g;
}

// Keys that document a controller file (how its numbers were derived, what the loop figures
// are) and do not configure anything. Tests check the recorded figures against the code.
void skip_documentation(ObjectReader& r) {
  (void)r.string("description", "");
  if (r.has("derivation")) (void)r.raw("derivation");
  if (r.has("loop_figures")) (void)r.raw("loop_figures");
}

control::AxisArray read_bias(ObjectReader& section, std::size_t axes) {
  control::AxisArray bias{};
  if (!section.has("bias_A")) return bias;
  auto list = section.array("bias_A");
  if (list.size() != axes) {
    list.fail_here("must list one current per axis (" + std::to_string(axes) + "), got " +
                   std::to_string(list.size()));
  }
  for (std::size_t a = 0; a < axes; ++a) bias[a] = list.number(a, Range{-100.0, 100.0});
  return bias;
}

template <std::size_t N>
std::array<double, N> read_diagonal(ObjectReader& r, std::string_view key, Range range,
                                    const std::array<double, N>& fallback) {
  if (!r.has(key)) return fallback;
  auto list = r.array(key);
  if (list.size() != N) {
    list.fail_here("must list " + std::to_string(N) + " diagonal entries, got " +
                   std::to_string(list.size()));
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = list.number(i, range);
  return out;
}

// "decoupled_lqr": paper B's inverse + LQR on model B's two axes, with the "pid" section (and
// "bias_A") as its fallback. The nominal model is a model B parameter file, optionally changed
// by "overrides", so that a scenario can perturb the plant while the controller stays nominal.
std::unique_ptr<control::Controller> make_decoupled_lqr(ObjectReader& section,
                                                        const control::PidGains& fallback,
                                                        std::size_t axes, double control_period_s) {
  if (axes != 2) {
    section.fail("kind",
                 "decoupled_lqr drives model B's two axes (x, y), not " + std::to_string(axes));
  }
  const control::AxisArray bias = read_bias(section, axes);
  auto d = section.object("decoupled_lqr");
  const std::vector<daemon::ParamSpec> specs = daemon::model_b_param_specs();
  const std::string path = daemon::resolve_repo_path(d.string("plant_params"));
  daemon::PlantParamSet nominal = daemon::load_plant_params(path, "B", specs, true);
  if (auto overrides = d.optional_object("overrides")) {
    daemon::apply_overrides(*overrides, specs, nominal);
  }
  control::DecoupledLqrParams p;
  p.nominal = daemon::hybrid_bearing_params(nominal);
  p.q = read_diagonal<4>(d, "q", kNonNegative, p.q);
  p.r = read_diagonal<2>(d, "r", kPositive, p.r);
  p.form = d.choice("form", {"discrete", "continuous"}, "discrete") == "continuous"
               ? control::LqrForm::kContinuous
               : control::LqrForm::kDiscrete;
  p.delay_samples = static_cast<int>(d.integer("delay_samples", 1, 0, control::kMaxDelaySamples));
  if (auto o = d.optional_object("observer")) {
    p.observer_bandwidth_rad_s =
        o->number("bandwidth_rad_s", p.observer_bandwidth_rad_s, Range{1.0, 1e6});
    p.disturbance_bandwidth_rad_s =
        o->number("disturbance_bandwidth_rad_s", p.disturbance_bandwidth_rad_s, Range{0.0, 1e6});
    p.current_correction = o->number("current_correction", p.current_correction, Range{0.0, 1.0});
    o->finish();
  }
  p.output_limit_A = d.number("output_limit_A", nominal.at("current_limit"), kPositive);
  p.min_determinant_ratio =
      d.number("min_determinant_ratio", p.min_determinant_ratio, Range{1e-3, 1.0});
  d.finish();
  try {
    return std::make_unique<control::DecoupledLqrController>(p, fallback, bias, control_period_s);
  } catch (const std::invalid_argument& e) {
    section.fail_here(std::string("decoupled_lqr: ") + e.what());
  } catch (const std::domain_error& e) {
    section.fail_here(std::string("decoupled_lqr: no LQR design: ") + e.what());
  }
}

}  // namespace

std::unique_ptr<control::Controller> make_controller(ObjectReader& section, std::size_t axes,
                                                     double control_period_s) {
  skip_documentation(section);
  const std::string kind = section.choice("kind", {"pid", "decoupled_lqr"});
  auto pid_section = section.object("pid");
  const control::PidGains gains = read_pid_gains(pid_section, control_period_s);
  pid_section.finish();
  if (kind == "decoupled_lqr") return make_decoupled_lqr(section, gains, axes, control_period_s);
  auto controller = std::make_unique<control::PidController>(axes, gains, control_period_s);
  (void)controller->set_bias(read_bias(section, axes));
  return controller;
}

}  // namespace ambd::config
