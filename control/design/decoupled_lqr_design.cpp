#include "control/design/decoupled_lqr_design.hpp"

#include <cmath>
#include <stdexcept>

#include "control/dsp/state_space.hpp"
#include "control/plant/hybrid_bearing.hpp"

namespace ambd::control {
namespace {

using Eigen::MatrixXd;

void check(const DecoupledLqrSpec& s) {
  for (double q : s.q) {
    if (!(q >= 0.0) || !std::isfinite(q)) throw std::invalid_argument("LQR q must be >= 0");
  }
  for (double r : s.r) {
    if (!(r > 0.0) || !std::isfinite(r)) throw std::invalid_argument("LQR r must be > 0");
  }
  if (s.form == LqrForm::kDiscrete) {
    if (!(s.ts_s > 0.0) || !std::isfinite(s.ts_s)) {
      throw std::invalid_argument("the control period must be positive");
    }
    if (!(s.amplifier_time_constant_s > 0.0) || !std::isfinite(s.amplifier_time_constant_s)) {
      throw std::invalid_argument("the amplifier time constant must be positive");
    }
    if (s.delay_samples < 0 || s.delay_samples > kMaxDelaySamples) {
      throw std::invalid_argument("delay_samples must be in [0, " +
                                  std::to_string(kMaxDelaySamples) + "]");
    }
  }
}

}  // namespace

void decoupled_axis_model(double ts_s, double amplifier_time_constant_s, int delay_samples,
                          MatrixXd& a, MatrixXd& b) {
  // [x, x', alpha] with alpha the realised acceleration, alpha' = (w - alpha) / T, w held.
  const double tau = amplifier_time_constant_s;
  StateSpace chain;
  chain.A = MatrixXd::Zero(3, 3);
  chain.A(0, 1) = chain.A(1, 2) = 1.0;
  chain.A(2, 2) = -1.0 / tau;
  chain.B = MatrixXd::Zero(3, 1);
  chain.B(2, 0) = 1.0 / tau;
  chain.C = MatrixXd::Zero(1, 3);
  chain.D = MatrixXd::Zero(1, 1);
  const StateSpace d = zoh(chain, ts_s);
  const double pole = std::exp(-ts_s / tau);
  // Over the period that starts at k the amplifier inverse holds w = (phi_new - a phi_old) /
  // (1 - a), phi_old = alpha_k the acceleration reached at k, so alpha_{k+1} = phi_new exactly:
  // phi_new = phi_{k-delay}, phi_old = phi_{k-1-delay}.
  const Eigen::Vector2d e_new = d.B.topRows(2).col(0) / (1.0 - pole);
  const Eigen::Vector2d e_old = d.A.block(0, 2, 2, 1).col(0) - pole * e_new;
  const int n = 3 + delay_samples;
  a = MatrixXd::Zero(n, n);
  b = MatrixXd::Zero(n, 1);
  a.topLeftCorner(2, 2) = d.A.topLeftCorner(2, 2);
  // z index 1 + j holds phi_{k-j}, j = 1 .. delay + 1.
  a.block(0, 2 + delay_samples, 2, 1) += e_old;
  if (delay_samples >= 1) {
    a.block(0, 1 + delay_samples, 2, 1) += e_new;
  } else {
    b.topRows(2) += e_new;
  }
  b(2, 0) = 1.0;
  for (int j = 2; j <= delay_samples + 1; ++j) a(1 + j, j) = 1.0;
}

DecoupledLqr design_decoupled_lqr(const DecoupledLqrSpec& spec) {
  check(spec);
  DecoupledLqr out;
  out.spec = spec;
  const int n = decoupled_states_per_axis(spec.form, spec.delay_samples);
  out.states_per_axis = n;
  MatrixXd axis_a;
  MatrixXd axis_b;
  double weight_scale = 1.0;
  if (spec.form == LqrForm::kContinuous) {
    axis_a = MatrixXd::Zero(2, 2);
    axis_a(0, 1) = 1.0;
    axis_b = MatrixXd::Zero(2, 1);
    axis_b(1, 0) = 1.0;
  } else {
    decoupled_axis_model(spec.ts_s, spec.amplifier_time_constant_s, spec.delay_samples, axis_a,
                         axis_b);
    weight_scale = spec.ts_s;
  }
  out.a = MatrixXd::Zero(2 * n, 2 * n);
  out.b = MatrixXd::Zero(2 * n, 2);
  MatrixXd q = MatrixXd::Zero(2 * n, 2 * n);
  MatrixXd r = MatrixXd::Zero(2, 2);
  for (int axis = 0; axis < 2; ++axis) {
    out.a.block(axis * n, axis * n, n, n) = axis_a;
    out.b.block(axis * n, axis, n, 1) = axis_b;
    q(axis * n, axis * n) = spec.q[2 * axis] * weight_scale;
    q(axis * n + 1, axis * n + 1) = spec.q[2 * axis + 1] * weight_scale;
    r(axis, axis) = spec.r[axis] * weight_scale;
  }
  out.lqr = spec.form == LqrForm::kContinuous ? lqr_continuous(out.a, out.b, q, r)
                                              : lqr_discrete(out.a, out.b, q, r);
  return out;
}

DecoupledLqrSpec decoupled_lqr_spec(const DecoupledLqrParams& params, double ts_s) {
  DecoupledLqrSpec s;
  s.q = params.q;
  s.r = params.r;
  s.form = params.form;
  s.ts_s = ts_s;
  s.amplifier_time_constant_s = plant::current_amplifier_constants(params.nominal).time_constant_s;
  s.delay_samples = params.delay_samples;
  return s;
}

DecoupledLqrController make_decoupled_lqr_controller(const DecoupledLqrParams& params,
                                                     const PidGains& fallback_gains,
                                                     const AxisArray& fallback_bias_A,
                                                     double ts_s) {
  const DecoupledLqr design = design_decoupled_lqr(decoupled_lqr_spec(params, ts_s));
  return DecoupledLqrController(params, design.lqr.k, fallback_gains, fallback_bias_A, ts_s);
}

}  // namespace ambd::control
