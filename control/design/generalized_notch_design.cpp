#include "control/design/generalized_notch_design.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace ambd::control {
namespace {

// "i_ref_xA [A]" -> "i_xA [A]".
std::string current_state_name(const std::string& input_name) {
  const std::string prefix = "i_ref_";
  if (input_name.rfind(prefix, 0) != 0) {
    throw std::invalid_argument("GnfLoopModel: input \"" + input_name +
                                "\" is not a current reference");
  }
  return "i_" + input_name.substr(prefix.size());
}

StateSpace displacement_and_current_outputs(const plant::LinearModel& p, std::size_t axes) {
  const auto n = static_cast<Eigen::Index>(axes);
  if (p.b.cols() != n || p.c.rows() != n || p.input_names.size() != axes) {
    throw std::invalid_argument("GnfLoopModel: the plant's axes differ from the controller's");
  }
  StateSpace s;
  s.A = p.a;
  s.B = p.b;
  s.C = Eigen::MatrixXd::Zero(2 * n, p.a.rows());
  s.D = Eigen::MatrixXd::Zero(2 * n, n);
  s.C.topRows(n) = p.c;
  s.D.topRows(n) = p.d;
  for (std::size_t a = 0; a < axes; ++a) {
    const std::string name = current_state_name(p.input_names[a]);
    bool found = false;
    for (std::size_t k = 0; k < p.state_names.size(); ++k) {
      if (p.state_names[k] == name) {
        s.C(n + static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(k)) = 1.0;
        found = true;
      }
    }
    if (!found) throw std::invalid_argument("GnfLoopModel: the plant has no state " + name);
  }
  return s;
}

}  // namespace

GnfLoopModel::GnfLoopModel(const plant::LinearModel& plant,
                           const LinearisableController& controller, std::size_t axes,
                           const GnfDesignSettings& settings)
    : zoh_(zoh(displacement_and_current_outputs(plant, axes), settings.ts_s)),
      controller_(&controller),
      axes_(axes),
      settings_(settings) {
  if (settings.delay_samples < 0) throw std::invalid_argument("GnfLoopModel: delay_samples < 0");
}

Eigen::MatrixXcd GnfLoopModel::injection_response(double omega_rad_s,
                                                  GnfObjective objective) const {
  const auto n = static_cast<Eigen::Index>(axes_);
  const std::complex<double> delay =
      std::pow(std::polar(1.0, -omega_rad_s * settings_.ts_s), settings_.delay_samples);
  const Eigen::MatrixXcd p = frequency_response(zoh_, omega_rad_s) * delay;
  const Eigen::MatrixXcd px = p.topRows(n);
  const Eigen::MatrixXcd pi = p.bottomRows(n);
  Eigen::MatrixXcd c = Eigen::MatrixXcd::Zero(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    c(a, a) = controller_->axis_response(static_cast<std::size_t>(a), omega_rad_s);
  }
  const Eigen::MatrixXcd input_sensitivity =
      (Eigen::MatrixXcd::Identity(n, n) + c * px).partialPivLu().inverse();
  switch (objective) {
    case GnfObjective::kCurrent:
      return pi * input_sensitivity;
    case GnfObjective::kDisplacement:
      return px * input_sensitivity;
    case GnfObjective::kForce: {
      Eigen::MatrixXcd mix = Eigen::MatrixXcd::Identity(n, n);
      if (n == 4) {
        for (Eigen::Index a = 0; a < 4; ++a) {
          mix(a, a) = settings_.bearing_mix_own;
          mix(a, (a + 2) % 4) = settings_.bearing_mix_other;
        }
      }
      return (settings_.k_i_N_A * pi + settings_.k_x_N_m * mix * px) * input_sensitivity;
    }
  }
  throw std::invalid_argument("GnfLoopModel: unknown objective");
}

GeneralizedNotchTable design_generalized_notch_table(
    const std::function<plant::LinearModel(double speed_hz)>& plant,
    const LinearisableController& controller, std::size_t axes, const GnfDesignSettings& settings,
    std::span<const int> orders, std::span<const GnfObjective> objectives,
    const GnfSpeedGrid& grid) {
  if (orders.size() != objectives.size()) {
    throw std::invalid_argument("design_generalized_notch_table: one objective per order");
  }
  GeneralizedNotchTable table(axes, orders.size(), grid.first_hz, grid.step_hz, grid.points);
  const auto n = static_cast<Eigen::Index>(axes);
  for (std::size_t i = 0; i < grid.points; ++i) {
    const double speed_hz = table.speed_hz(i);
    const GnfLoopModel loop(plant(speed_hz), controller, axes, settings);
    for (std::size_t o = 0; o < orders.size(); ++o) {
      const double omega = 2.0 * std::numbers::pi * speed_hz * orders[o];
      const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(loop.injection_response(omega, objectives[o]));
      if (!(lu.rcond() > 1e-12)) {
        throw std::domain_error("design_generalized_notch_table: the loop response of order " +
                                std::to_string(orders[o]) + " is singular at " +
                                std::to_string(speed_hz) + " Hz");
      }
      const Eigen::MatrixXcd t = lu.inverse();
      GnfMatrix m{};
      for (Eigen::Index r = 0; r < n; ++r) {
        for (Eigen::Index k = 0; k < n; ++k) {
          m[static_cast<std::size_t>(r) * kMaxAxes + static_cast<std::size_t>(k)] = t(r, k);
        }
      }
      table.set(i, o, m);
    }
  }
  return table;
}

}  // namespace ambd::control
