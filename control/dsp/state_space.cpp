#include "control/dsp/state_space.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <unsupported/Eigen/MatrixFunctions>

#include "control/dsp/polynomial.hpp"

namespace ambd::control {
namespace {

// exp(M) via a diagonal similarity by powers of two (Parlett-Reinsch balancing, exact in
// floating point): exp(M) = S exp(S^-1 M S) S^-1. Physical states are badly scaled against each
// other (m and m/s in the same matrix, entries from 1e-4 to 1e3 after multiplying by Ts), and
// scaling-and-squaring on the unbalanced matrix loses several digits; balanced, it keeps ~1e-15.
Eigen::MatrixXd balanced_exp(Eigen::MatrixXd m) {
  const Eigen::Index n = m.rows();
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(n);
  constexpr double kRadix = 2.0;
  for (bool done = false; !done;) {
    done = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      double c = m.col(i).cwiseAbs().sum() - std::abs(m(i, i));
      double r = m.row(i).cwiseAbs().sum() - std::abs(m(i, i));
      if (c == 0.0 || r == 0.0) continue;
      const double sum = c + r;
      double f = 1.0;
      while (c < r / kRadix) {
        f *= kRadix;
        c *= kRadix * kRadix;
      }
      while (c > r * kRadix) {
        f /= kRadix;
        c /= kRadix * kRadix;
      }
      if ((c + r) / f < 0.95 * sum) {
        done = false;
        scale(i) *= f;
        m.row(i) /= f;
        m.col(i) *= f;
      }
    }
  }
  const Eigen::MatrixXd e = m.exp();
  return scale.asDiagonal() * e * scale.cwiseInverse().asDiagonal();
}

}  // namespace

void validate(const StateSpace& sys) {
  const Eigen::Index n = sys.A.rows();
  if (sys.A.cols() != n || sys.B.rows() != n || sys.C.cols() != n || sys.D.rows() != sys.C.rows() ||
      sys.D.cols() != sys.B.cols()) {
    throw std::invalid_argument("StateSpace: matrix sizes do not agree");
  }
  if (!sys.A.allFinite() || !sys.B.allFinite() || !sys.C.allFinite() || !sys.D.allFinite()) {
    throw std::invalid_argument("StateSpace: non-finite entry");
  }
  if (!(std::isfinite(sys.ts_s) && sys.ts_s >= 0.0)) {
    throw std::invalid_argument("StateSpace: ts_s must be finite and >= 0");
  }
}

StateSpace to_state_space(const ContinuousTf& h) {
  if (!h.proper()) throw std::invalid_argument("to_state_space: improper transfer function");
  const std::vector<double>& den = h.den();
  const std::size_t n = h.order();
  const auto ni = static_cast<Eigen::Index>(n);
  // Numerator padded to n + 1 coefficients, everything divided by the leading den coefficient.
  std::vector<double> num(n + 1 - h.num().size(), 0.0);
  num.insert(num.end(), h.num().begin(), h.num().end());
  const double lead = den[0];

  StateSpace sys;
  sys.A = Eigen::MatrixXd::Zero(ni, ni);
  sys.B = Eigen::MatrixXd::Zero(ni, 1);
  sys.C = Eigen::MatrixXd::Zero(1, ni);
  sys.D = Eigen::MatrixXd::Constant(1, 1, num[0] / lead);
  const double d = sys.D(0, 0);
  for (std::size_t i = 1; i <= n; ++i) {
    const auto col = static_cast<Eigen::Index>(i - 1);
    const double ai = den[i] / lead;
    sys.A(0, col) = -ai;
    sys.C(0, col) = num[i] / lead - d * ai;  // strictly proper remainder N/D - d
  }
  for (Eigen::Index i = 1; i < ni; ++i) sys.A(i, i - 1) = 1.0;
  if (ni > 0) sys.B(0, 0) = 1.0;
  return sys;
}

StateSpace zoh(const StateSpace& continuous, double ts_s) {
  validate(continuous);
  if (continuous.discrete()) throw std::invalid_argument("zoh: model is already discrete");
  if (!(std::isfinite(ts_s) && ts_s > 0.0)) {
    throw std::invalid_argument("zoh: sampling period must be finite and > 0");
  }
  const Eigen::Index n = continuous.states();
  const Eigen::Index m = continuous.inputs();
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = continuous.A * ts_s;
  augmented.topRightCorner(n, m) = continuous.B * ts_s;
  const Eigen::MatrixXd e = balanced_exp(std::move(augmented));

  StateSpace out;
  out.A = e.topLeftCorner(n, n);
  out.B = e.topRightCorner(n, m);
  out.C = continuous.C;
  out.D = continuous.D;
  out.ts_s = ts_s;
  return out;
}

Eigen::MatrixXcd evaluate(const StateSpace& sys, std::complex<double> x) {
  validate(sys);
  const Eigen::Index n = sys.states();
  Eigen::MatrixXcd out = sys.D.cast<std::complex<double>>();
  if (n == 0) return out;
  const Eigen::MatrixXcd resolvent =
      x * Eigen::MatrixXcd::Identity(n, n) - sys.A.cast<std::complex<double>>();
  out += sys.C.cast<std::complex<double>>() *
         resolvent.partialPivLu().solve(sys.B.cast<std::complex<double>>());
  return out;
}

Eigen::MatrixXcd frequency_response(const StateSpace& sys, double omega_rad_s) {
  const std::complex<double> x = sys.discrete() ? std::polar(1.0, omega_rad_s * sys.ts_s)
                                                : std::complex<double>(0.0, omega_rad_s);
  return evaluate(sys, x);
}

DiscreteTf to_discrete_tf(const StateSpace& discrete_siso) {
  validate(discrete_siso);
  if (!discrete_siso.discrete()) throw std::invalid_argument("to_discrete_tf: model is continuous");
  if (discrete_siso.inputs() != 1 || discrete_siso.outputs() != 1) {
    throw std::invalid_argument("to_discrete_tf: model is not single-input single-output");
  }
  // a(q) = det(I - A q) (q = z^-1, the characteristic polynomial read backwards), and
  // b(q) = a(q) H(q) truncated at q^n with the Markov parameters h_0 = D, h_k = C A^(k-1) B.
  // Unlike det(zI - A + BC) - det(zI - A), which cancels terms of order one to leave terms of
  // order Ts^n, this sums quantities of the size of the result and keeps full relative accuracy.
  const std::vector<double> den = poly::characteristic(discrete_siso.A);
  const std::size_t n = den.size() - 1;
  std::vector<double> markov(n + 1);
  markov[0] = discrete_siso.D(0, 0);
  Eigen::VectorXd v = discrete_siso.B.col(0);
  for (std::size_t k = 1; k <= n; ++k) {
    markov[k] = discrete_siso.C.row(0).dot(v);
    v = discrete_siso.A * v;
  }
  std::vector<double> num(n + 1, 0.0);
  for (std::size_t k = 0; k <= n; ++k) {
    for (std::size_t i = 0; i <= k; ++i) num[k] += den[i] * markov[k - i];
  }
  return DiscreteTf(num, den, discrete_siso.ts_s);
}

}  // namespace ambd::control
