#include "control/controllers/stiffness_compensation.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ambd::control {

std::string_view stiffness_compensation_problem(const StiffnessCompensationParams& p) noexcept {
  if (!(std::isfinite(p.dt_s) && p.dt_s > 0.0)) return "dt_s must be finite and > 0";
  if (!std::isfinite(p.k_x_N_m)) return "k_x_N_m must be finite";
  if (!std::isfinite(p.k_i_N_A) || p.k_i_N_A == 0.0) return "k_i_N_A must be finite and non-zero";
  if (!(std::isfinite(p.eps1) && p.eps1 >= 0.0)) return "eps1 must be finite and >= 0";
  switch (p.form) {
    case StiffnessCompensationForm::kDirect:
      break;
    case StiffnessCompensationForm::kResonant:
      if (p.eps1 * p.dt_s > 0.5) return "resonant eps1 * dt_s must be <= 0.5";
      break;
    default:
      return "unknown form";
  }
  return {};
}

StiffnessCompensation::StiffnessCompensation(const StiffnessCompensationParams& params)
    : params_(params) {
  if (const std::string_view why = stiffness_compensation_problem(params); !why.empty()) {
    throw std::invalid_argument("StiffnessCompensation: " + std::string(why));
  }
  ratio_A_per_m_ = params.k_x_N_m / params.k_i_N_A;
}

void StiffnessCompensation::reset() noexcept {
  xi0_ = xi1_ = 0.0;
  target_A_ = 0.0;
}

bool StiffnessCompensation::set_stiffness(double k_x_N_m, double k_i_N_A) noexcept {
  if (!std::isfinite(k_x_N_m) || !std::isfinite(k_i_N_A) || k_i_N_A == 0.0) return false;
  const double ratio = k_x_N_m / k_i_N_A;
  if (!std::isfinite(ratio)) return false;
  params_.k_x_N_m = k_x_N_m;
  params_.k_i_N_A = k_i_N_A;
  ratio_A_per_m_ = ratio;
  return true;
}

bool StiffnessCompensation::set_eps1(double eps1) noexcept {
  StiffnessCompensationParams p = params_;
  p.eps1 = eps1;
  if (!stiffness_compensation_problem(p).empty()) return false;
  params_.eps1 = eps1;
  return true;
}

double StiffnessCompensation::step(double x_hat_m, double current_A, double omega_rad_s) noexcept {
  if (!std::isfinite(x_hat_m) || !std::isfinite(current_A) || !std::isfinite(omega_rad_s)) {
    ++rejected_;
    return target_A_;
  }
  if (params_.form == StiffnessCompensationForm::kDirect) {
    target_A_ = -params_.eps1 * ratio_A_per_m_ * x_hat_m;
    return target_A_;
  }
  // Resonant: the target uses the state before this sample's update (one sample of the
  // oscillator's own delay, as a sampled integrator has).
  const double target = -params_.eps1 * xi0_;
  const double u = current_A + ratio_A_per_m_ * x_hat_m;
  const double wt = omega_rad_s * params_.dt_s;
  const double c = std::cos(wt);
  const double s = std::sin(wt);
  // Gamma = integral of e^{A tau} B over one period: [sin(W Ts), 1 - cos(W Ts)] / W.
  double g0 = params_.dt_s;
  double g1 = 0.0;
  if (std::abs(omega_rad_s) > 1e-9) {
    g0 = s / omega_rad_s;
    g1 = (1.0 - c) / omega_rad_s;
  }
  const double xi0 = c * xi0_ - s * xi1_ + g0 * u;
  const double xi1 = s * xi0_ + c * xi1_ + g1 * u;
  if (!std::isfinite(xi0) || !std::isfinite(xi1) || !std::isfinite(target)) {
    ++rejected_;
    return target_A_;
  }
  xi0_ = xi0;
  xi1_ = xi1;
  target_A_ = target;
  return target_A_;
}

}  // namespace ambd::control
