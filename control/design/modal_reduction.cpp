#include "control/design/modal_reduction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "control/controllers/compound_controller.hpp"
#include "control/design/format_text.hpp"

namespace ambd::control {
namespace {

using cd = std::complex<double>;
constexpr double kExact = 1e-9;
constexpr cd kJ{0.0, 1.0};

double sign_of(RotorMode mode) {
  return mode == RotorMode::kTranslational ? 1.0 : -1.0;
}

// The real model seen through a mode's inputs and outputs (x and y).
struct ModalView {
  Eigen::VectorXd b_x, b_y;
  Eigen::RowVectorXd c_x, c_y;  // displacement (A +- B) / 2
  Eigen::RowVectorXd i_x, i_y;  // current (i_A +- i_B) / 2
};

ModalView view(const plant::LinearModel& m, RotorMode mode) {
  const double s = sign_of(mode);
  const Eigen::Index n = m.a.rows();
  ModalView v;
  v.b_x = m.b.col(0) + s * m.b.col(2);
  v.b_y = m.b.col(1) + s * m.b.col(3);
  v.c_x = 0.5 * (m.c.row(0) + s * m.c.row(2));
  v.c_y = 0.5 * (m.c.row(1) + s * m.c.row(3));
  auto current = [&](Eigen::Index a, Eigen::Index b) {
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(n);
    r(driven_state(m, a, "modal reduction")) += 0.5;
    r(driven_state(m, b, "modal reduction")) += 0.5 * s;
    return r;
  };
  v.i_x = current(0, 2);
  v.i_y = current(1, 3);
  return v;
}

// Orthonormal basis of the Krylov space of a from w (Arnoldi, two Gram-Schmidt passes).
Eigen::MatrixXcd krylov_basis(const Eigen::MatrixXcd& a, const Eigen::VectorXcd& w) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXcd q(n, 0);
  Eigen::VectorXcd v = w;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double before = v.norm();
    for (int pass = 0; pass < 2; ++pass) {
      for (Eigen::Index j = 0; j < q.cols(); ++j) v -= q.col(j).dot(v) * q.col(j);
    }
    if (!(before > 0.0) || v.norm() <= kExact * before) break;
    q.conservativeResize(n, q.cols() + 1);
    q.col(q.cols() - 1) = v / v.norm();
    v = a * q.col(q.cols() - 1);
  }
  return q;
}

struct Reduced {
  AxisChannel channel;
  Eigen::Index dimension = 0;
};

Reduced reduce(const plant::LinearModel& m, const ModalView& v) {
  Eigen::MatrixXcd a = m.a.cast<cd>();
  const Eigen::VectorXd scale = balance(a);  // a = S^-1 A S
  const Eigen::VectorXcd w0 =
      (v.b_x.cast<cd>() - kJ * v.b_y.cast<cd>()).cwiseQuotient(scale.cast<cd>());
  const Eigen::MatrixXcd w = krylov_basis(a, w0);
  Reduced r;
  r.dimension = w.cols();
  const Eigen::MatrixXcd wh = w.adjoint();
  r.channel.a = wh * a * w;
  r.channel.b = wh * w0;
  r.channel.c_x = v.c_x.cwiseProduct(scale.transpose()).cast<cd>() * w;
  r.channel.c_i = v.i_x.cwiseProduct(scale.transpose()).cast<cd>() * w;
  for (Eigen::Index k = 0; k < r.dimension; ++k) {
    r.channel.state_names.push_back("mode state " + std::to_string(k));
  }
  return r;
}

cd response(const AxisChannel& ch, const Eigen::RowVectorXcd& c, double w) {
  const Eigen::MatrixXcd si =
      cd(0.0, w) * Eigen::MatrixXcd::Identity(ch.a.rows(), ch.a.cols()) - ch.a;
  return (c * si.partialPivLu().solve(ch.b))(0);
}

}  // namespace

const char* rotor_mode_name(RotorMode mode) noexcept {
  return mode == RotorMode::kTranslational ? "translational" : "conical";
}

ModalChannel modal_channel(const plant::LinearModel& m, RotorMode mode) {
  const Eigen::Index n = m.a.rows();
  if (m.b.cols() != 4 || m.c.rows() != 4 || m.a.cols() != n || m.b.rows() != n || m.c.cols() != n) {
    throw std::invalid_argument(
        "modal reduction: needs a linearisation with four axes (xA, yA, xB, yB)");
  }
  const RotorMode other_mode =
      mode == RotorMode::kTranslational ? RotorMode::kConical : RotorMode::kTranslational;
  const ModalView on = view(m, mode);
  const ModalView off = view(m, other_mode);
  const Reduced r = reduce(m, on);
  const Reduced other = reduce(m, off);
  ModalChannel out;
  out.channel = r.channel;
  // The real model's response at +-w against the complex channel's.
  const Eigen::MatrixXcd a = m.a.cast<cd>();
  for (double w : {10.0, 300.0, 3000.0, 20000.0}) {
    for (double sw : {w, -w}) {
      const Eigen::MatrixXcd si = cd(0.0, sw) * Eigen::MatrixXcd::Identity(n, n) - a;
      const auto lu = si.partialPivLu();
      const Eigen::VectorXcd vx = lu.solve(on.b_x.cast<cd>());
      const Eigen::VectorXcd vy = lu.solve(on.b_y.cast<cd>());
      auto check = [&](const Eigen::RowVectorXd& cx, const Eigen::RowVectorXd& cy,
                       const Eigen::RowVectorXcd& cc, const Eigen::RowVectorXd& ox,
                       const Eigen::RowVectorXd& oy) {
        const cd g = response(r.channel, cc, sw);
        const double scale = std::abs(g);
        const cd gx = (cx.cast<cd>() * vx)(0) + kJ * (cy.cast<cd>() * vx)(0);
        const cd gy = (cx.cast<cd>() * vy)(0) + kJ * (cy.cast<cd>() * vy)(0);
        out.reproduction_error = std::max(
            {out.reproduction_error, std::abs(gx - g) / scale, std::abs(gy - kJ * g) / scale});
        for (const Eigen::VectorXcd* v : {&vx, &vy}) {
          const double leak =
              std::max(std::abs((ox.cast<cd>() * *v)(0)), std::abs((oy.cast<cd>() * *v)(0)));
          out.off_mode_coupling = std::max(out.off_mode_coupling, leak / scale);
        }
      };
      check(on.c_x, on.c_y, r.channel.c_x, off.c_x, off.c_y);
      check(on.i_x, on.i_y, r.channel.c_i, off.i_x, off.i_y);
    }
  }
  const std::string name = rotor_mode_name(mode);
  if (!(out.off_mode_coupling <= kExact)) {
    throw std::invalid_argument(
        "modal reduction: the " + name + " inputs move the other mode's coordinate (relative " +
        format_text("%.2g", out.off_mode_coupling) +
        "): the two bearing planes are not mirror-symmetric (bearings or sensors differ)");
  }
  if (!(out.reproduction_error <= kExact)) {
    throw std::invalid_argument("modal reduction: the " + name +
                                " mode is not one complex channel in x + j y (relative error " +
                                format_text("%.2g", out.reproduction_error) +
                                "): the rotor is not rotationally symmetric");
  }
  if (2 * (r.dimension + other.dimension) != n) {
    throw std::invalid_argument("modal reduction: the two modes' inputs reach " +
                                std::to_string(2 * (r.dimension + other.dimension)) +
                                " real states of the plant's " + std::to_string(n) +
                                " (hidden dynamics, or modes that overlap)");
  }
  return out;
}

SampledAxisPlant sample_modal_plant(const plant::LinearModel& model, RotorMode mode, double ts_s) {
  return sample_channel(modal_channel(model, mode).channel, ts_s);
}

HarmonicDesign modal_harmonic_design(const CompoundController& c, int delay_samples,
                                     RotorMode mode) {
  const CompoundControllerParams& p = c.params();
  if (p.axes != 4) {
    throw std::invalid_argument("the modal analysis needs a compound controller on 4 axes");
  }
  if (p.parts.anf && !p.modal_notch) {
    throw std::invalid_argument(
        "the compound controller runs one notch per bearing plane (not modal_notch): one notch "
        "phase then acts on both rotor modes, and this analysis, which takes each mode with its "
        "own phase, refuses it (set notch.coordinates to modal)");
  }
  HarmonicDesign d = harmonic_design(c, delay_samples);
  d.theta_rad = c.notch(mode == RotorMode::kTranslational ? 0 : 1).params().theta_rad;
  d.gcm_params.k_x_N_m *= p.bearing_mix_own + sign_of(mode) * p.bearing_mix_other;
  return d;
}

}  // namespace ambd::control
