#include "daemon/controller_factory.hpp"

#include <limits>

#include "control/pid.hpp"
#include "control/pid_controller.hpp"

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

}  // namespace

std::unique_ptr<control::Controller> make_controller(ObjectReader& section, std::size_t axes,
                                                     double control_period_s) {
  skip_documentation(section);
  const std::string kind = section.choice("kind", {"pid"});
  auto pid_section = section.object("pid");
  const control::PidGains gains = read_pid_gains(pid_section, control_period_s);
  pid_section.finish();
  auto controller = std::make_unique<control::PidController>(axes, gains, control_period_s);
  if (section.has("bias_A")) {
    auto list = section.array("bias_A");
    if (list.size() != axes) {
      list.fail_here("must list one current per axis (" + std::to_string(axes) + "), got " +
                     std::to_string(list.size()));
    }
    control::AxisArray bias{};
    for (std::size_t a = 0; a < axes; ++a) bias[a] = list.number(a, Range{-100.0, 100.0});
    (void)controller->set_bias(bias);
  }
  return controller;
}

}  // namespace ambd::config
