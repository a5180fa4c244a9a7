#include "control/design/harmonic_loop_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "control/controllers/adaptive_notch.hpp"
#include "control/controllers/compound_controller.hpp"
#include "control/dsp/state_space.hpp"

namespace ambd::control {
namespace {

using cd = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

}  // namespace

Eigen::Index driven_state(const plant::LinearModel& m, Eigen::Index input, const char* who) {
  Eigen::Index found = -1;
  for (Eigen::Index s = 0; s < m.b.rows(); ++s) {
    if (m.b(s, input) == 0.0) continue;
    if (found >= 0) {
      throw std::invalid_argument(std::string(who) + ": an input drives several states");
    }
    found = s;
  }
  if (found < 0) throw std::invalid_argument(std::string(who) + ": an input drives no state");
  return found;
}

SampledAxisPlant sample_axis_plant(const plant::LinearModel& m, std::size_t axis, double ts_s) {
  const auto ax = static_cast<Eigen::Index>(axis);
  if (ax >= m.b.cols() || ax >= m.c.rows()) {
    throw std::invalid_argument("sample_axis_plant: axis out of range");
  }
  const Eigen::Index n = m.a.rows();
  const Eigen::Index current = driven_state(m, ax, "sample_axis_plant");
  // States reachable from the current through A's graph.
  std::vector<bool> reach(static_cast<std::size_t>(n), false);
  std::vector<Eigen::Index> stack{current};
  reach[static_cast<std::size_t>(current)] = true;
  while (!stack.empty()) {
    const Eigen::Index j = stack.back();
    stack.pop_back();
    for (Eigen::Index i = 0; i < n; ++i) {
      if (m.a(i, j) != 0.0 && !reach[static_cast<std::size_t>(i)]) {
        reach[static_cast<std::size_t>(i)] = true;
        stack.push_back(i);
      }
    }
  }
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!reach[static_cast<std::size_t>(i)]) continue;
    keep.push_back(i);
    for (Eigen::Index o = 0; o < m.c.rows(); ++o) {
      if (o != ax && m.c(o, i) != 0.0) {
        throw std::invalid_argument(
            "sample_axis_plant: the axis's current moves another axis (coupled plant)");
      }
    }
  }
  const auto k = static_cast<Eigen::Index>(keep.size());
  StateSpace cont;
  cont.A.resize(k, k);
  cont.B.resize(k, 1);
  cont.C = Eigen::MatrixXd::Zero(2, k);
  cont.D = Eigen::MatrixXd::Zero(2, 1);
  for (Eigen::Index r = 0; r < k; ++r) {
    for (Eigen::Index c = 0; c < k; ++c) cont.A(r, c) = m.a(keep[r], keep[c]);
    cont.B(r, 0) = m.b(keep[r], ax);
    cont.C(0, r) = m.c(ax, keep[r]);
    cont.C(1, r) = keep[r] == current ? 1.0 : 0.0;
  }
  const StateSpace d = zoh(cont, ts_s);
  SampledAxisPlant p;
  p.a = d.A.cast<cd>();
  p.b = d.B.col(0).cast<cd>();
  p.c_x = d.C.row(0).cast<cd>();
  p.c_i = d.C.row(1).cast<cd>();
  p.ts_s = ts_s;
  p.continuous.a = cont.A.cast<cd>();
  p.continuous.b = cont.B.col(0).cast<cd>();
  p.continuous.c_x = cont.C.row(0).cast<cd>();
  p.continuous.c_i = cont.C.row(1).cast<cd>();
  for (Eigen::Index r = 0; r < k; ++r) {
    p.continuous.state_names.push_back(
        static_cast<std::size_t>(keep[r]) < m.state_names.size() ? m.state_names[keep[r]] : "");
  }
  return p;
}

SampledAxisPlant sample_channel(const AxisChannel& ch, double ts_s) {
  const Eigen::Index n = ch.a.rows();
  if (ch.a.cols() != n || ch.b.size() != n || ch.c_x.size() != n || ch.c_i.size() != n) {
    throw std::invalid_argument("sample_channel: sizes disagree");
  }
  // The real form of c' = (P + jQ) c + (b_r + j b_i) u on (Re c, Im c) with inputs (Re u, Im u).
  StateSpace cont;
  cont.A.resize(2 * n, 2 * n);
  cont.A << ch.a.real(), -ch.a.imag(), ch.a.imag(), ch.a.real();
  cont.B.resize(2 * n, 2);
  cont.B << ch.b.real(), -ch.b.imag(), ch.b.imag(), ch.b.real();
  cont.C = Eigen::MatrixXd::Zero(1, 2 * n);
  cont.D = Eigen::MatrixXd::Zero(1, 2);
  const StateSpace d = zoh(cont, ts_s);
  SampledAxisPlant p;
  p.a = d.A.topLeftCorner(n, n).cast<cd>() + cd(0.0, 1.0) * d.A.bottomLeftCorner(n, n).cast<cd>();
  p.b = d.B.col(0).head(n).cast<cd>() + cd(0.0, 1.0) * d.B.col(0).tail(n).cast<cd>();
  p.c_x = ch.c_x;
  p.c_i = ch.c_i;
  p.ts_s = ts_s;
  p.continuous = ch;
  return p;
}

void require_isotropic_plane(const plant::LinearModel& model, std::size_t first, double ts_s) {
  const SampledAxisPlant a = sample_axis_plant(model, first, ts_s);
  const SampledAxisPlant b = sample_axis_plant(model, first + 1, ts_s);
  auto response = [](const SampledAxisPlant& p, double w) {
    const cd z = std::polar(1.0, w * p.ts_s);
    const Eigen::MatrixXcd zi = z * Eigen::MatrixXcd::Identity(p.a.rows(), p.a.cols()) - p.a;
    const Eigen::VectorXcd v = zi.partialPivLu().solve(p.b);
    return std::pair<cd, cd>((p.c_x * v)(0), (p.c_i * v)(0));
  };
  for (double w : {10.0, 300.0, 3000.0, 20000.0}) {
    const auto [xa, ia] = response(a, w);
    const auto [xb, ib] = response(b, w);
    if (std::abs(xa - xb) > 1e-9 * std::abs(xa) || std::abs(ia - ib) > 1e-9 * std::abs(ia)) {
      throw std::invalid_argument(
          "the bearing plane is not isotropic (x and y differ): the plane analysis needs x = y");
    }
  }
}

HarmonicDesign harmonic_design(const CompoundController& c, int delay_samples) {
  const CompoundControllerParams& p = c.params();
  HarmonicDesign d;
  d.ts_s = p.dt_s;
  d.delay_samples = delay_samples;
  d.pid_gains = p.pid;
  d.pid = c.pid().axis(0).difference_equation();
  d.rc = p.parts.rc;
  d.anf = p.parts.anf;
  d.gcm = p.parts.gcm;
  const RepetitiveController& rc = c.rc(0);
  d.rc_params = rc.params();
  d.rc_tooth_1x =
      p.parts.anf ? std::min(p.rc_forgetting_1x, d.rc_params.forgetting) : d.rc_params.forgetting;
  d.rc_input = rc.input_stage().coefficients();
  for (std::size_t i = 0; i < rc.output_stage().size(); ++i) {
    d.rc_output.push_back(rc.output_stage().section(i).coefficients());
  }
  d.eps_rad_s = c.notch(0).params().eps_rad_s;
  d.theta_rad = c.notch(0).params().theta_rad;
  d.gcm_params = p.gcm;
  d.gcm_feedforward = p.gcm_feedforward;
  d.amplifier_bandwidth_rad_s = p.amplifier_bandwidth_rad_s;
  d.current_loop_delay_s = p.current_loop_delay_s;
  return d;
}

std::complex<double> rc_compensator_unit_gain(const HarmonicDesign& d, double w) {
  const cd z = std::polar(1.0, w * d.ts_s);
  cd h = d.rc_input.evaluate(z);
  for (const BiquadCoefficients& s : d.rc_output) h *= s.evaluate(z);
  return h * std::polar(1.0, w * d.rc_params.lead_samples * d.ts_s);
}

PlaneClosedLoop::PlaneClosedLoop(const SampledAxisPlant& plant, const HarmonicDesign& design,
                                 double speed_hz, HarmonicModelOptions options)
    : plant_(plant), design_(design), speed_hz_(speed_hz) {
  if (!(std::isfinite(speed_hz) && speed_hz > 0.0)) {
    throw std::invalid_argument("PlaneClosedLoop: speed_hz must be > 0");
  }
  const double ts = design.ts_s;
  omega_rad_s_ = kTwoPi * speed_hz;
  n_rev_ = 1.0 / (speed_hz * ts);
  rotation_ = std::polar(1.0, omega_rad_s_ * ts);
  const double wa = design.amplifier_bandwidth_rad_s;
  ff_inverse_ = cd(1.0, wa > 0.0 ? omega_rad_s_ / wa : 0.0) *
                std::polar(1.0, omega_rad_s_ * design.current_loop_delay_s);
  const double c = std::cos(omega_rad_s_ * ts);
  const double s = std::sin(omega_rad_s_ * ts);
  osc_phi_ << c, -s, s, c;
  osc_gamma_ << s / omega_rad_s_, (1.0 - c) / omega_rad_s_;

  if (design.rc) {
    // Harmonics strictly below Nyquist, and Nyquist itself for an even whole N.
    const int full = static_cast<int>(std::ceil(n_rev_ / 2.0)) - 1;
    const int h_max = std::min(full, options.max_harmonics);
    complete_ = h_max == full;
    const double af = design.rc_params.forgetting;
    const double lead = design.rc_params.lead_samples;
    const double g_mag = std::pow(af, lead / n_rev_ - 1.0) / n_rev_;
    auto add = [&](int h) {
      const double tooth = h == 0 ? (options.dc_tooth_removed ? 0.0 : af)
                                  : (std::abs(h) == 1 ? design.rc_tooth_1x : af);
      if (tooth <= 0.0) return;
      const double wh = h * omega_rad_s_ * ts;
      harmonics_.push_back(
          {h, std::polar(std::pow(tooth, 1.0 / n_rev_), wh), std::polar(g_mag, wh * lead)});
    };
    for (int h = -h_max; h <= h_max; ++h) add(h);
    const double whole = std::round(n_rev_);
    if (complete_ && std::abs(n_rev_ - whole) < 1e-9 && static_cast<long>(whole) % 2 == 0) {
      add(static_cast<int>(whole) / 2);
    }
    if (harmonics_.empty()) throw std::invalid_argument("PlaneClosedLoop: RC without harmonics");
  }

  Eigen::Index n = 0;
  i_plant_ = n;
  n_plant_ = plant.a.rows();
  n += n_plant_;
  i_delay_ = n;
  n += design.delay_samples;
  i_pid_ = n;
  n += 3;
  if (design.anf) i_notch_ = n++;
  if (design.gcm && design.gcm_params.form == StiffnessCompensationForm::kResonant) {
    i_osc_ = n;
    n += 2;
  }
  if (design.rc) {
    i_rc_in_ = n;
    n += 2;
    i_modes_ = n;
    n += static_cast<Eigen::Index>(harmonics_.size());
    i_rc_out_ = n;
    n += 2 * static_cast<Eigen::Index>(design.rc_output.size());
  }
  n_ = n;
}

std::complex<double> PlaneClosedLoop::kappa(double theta_rad, double eps_rad_s) const {
  return AdaptiveNotch({design_.ts_s, eps_rad_s, theta_rad}).correction_gain();
}

void PlaneClosedLoop::step(const Eigen::VectorXcd& s, cd ext, Broken broken, cd kappa,
                           double rc_gain, Eigen::VectorXcd& next, cd& out) const {
  next.setZero(n_);
  out = 0.0;
  const HarmonicDesign& d = design_;
  const Eigen::VectorXcd p = s.segment(i_plant_, n_plant_);
  const cd x = (plant_.c_x * p)(0);
  const cd i = (plant_.c_i * p)(0);

  cd e = x;
  cd x_hat = 0.0;
  if (d.anf) {
    const cd z = broken == Broken::kNotch ? ext : s(i_notch_);
    e = x - z;
    x_hat = z;
    if (broken == Broken::kNotch) {
      out = e;
    } else {
      next(i_notch_) = rotation_ * (z + kappa * e);
    }
  }

  const PidDifferenceEquation& q = d.pid;
  const cd err = -e;
  const cd integral = s(i_pid_) + q.ki0 * err + q.ki1 * s(i_pid_ + 1);
  const cd deriv = q.ad * s(i_pid_ + 2) + q.bd * (err - s(i_pid_ + 1));
  cd u = q.kp * err + integral + deriv;
  next(i_pid_) = integral;
  next(i_pid_ + 1) = err;
  next(i_pid_ + 2) = deriv;

  cd target = 0.0;
  if (d.gcm) {
    const double ratio = d.gcm_params.k_x_N_m / d.gcm_params.k_i_N_A;
    if (broken == Broken::kTarget) {
      target = ext;
      out = i + ratio * x_hat;
    } else if (d.gcm_params.form == StiffnessCompensationForm::kDirect) {
      target = -d.gcm_params.eps1 * ratio * x_hat;
    } else {
      const cd xi0 = s(i_osc_);
      const cd xi1 = s(i_osc_ + 1);
      target = -d.gcm_params.eps1 * xi0;
      const cd in = i + ratio * x_hat;
      next(i_osc_) = osc_phi_(0, 0) * xi0 + osc_phi_(0, 1) * xi1 + osc_gamma_(0) * in;
      next(i_osc_ + 1) = osc_phi_(1, 0) * xi0 + osc_phi_(1, 1) * xi1 + osc_gamma_(1) * in;
    }
    if (d.gcm_feedforward) u += ff_inverse_ * target;
  }

  if (d.rc) {
    // G1' (transposed direct form II, as Biquad::step), the memory's harmonic modes, then the
    // output cascade.
    const BiquadCoefficients& g = d.rc_input;
    const cd in = i - target;
    const cd ein = g.b0 * in + s(i_rc_in_);
    next(i_rc_in_) = g.b1 * in - g.a1 * ein + s(i_rc_in_ + 1);
    next(i_rc_in_ + 1) = g.b2 * in - g.a2 * ein;
    cd read = 0.0;
    for (std::size_t h = 0; h < harmonics_.size(); ++h) {
      const auto k = i_modes_ + static_cast<Eigen::Index>(h);
      const cd m = harmonics_[h].rho * s(k) + ein;
      read += harmonics_[h].g * m;
      next(k) = m;
    }
    cd y = read;
    for (std::size_t j = 0; j < d.rc_output.size(); ++j) {
      const BiquadCoefficients& c = d.rc_output[j];
      const auto k = i_rc_out_ + 2 * static_cast<Eigen::Index>(j);
      const cd o = c.b0 * y + s(k);
      next(k) = c.b1 * y - c.a1 * o + s(k + 1);
      next(k + 1) = c.b2 * y - c.a2 * o;
      y = o;
    }
    u += rc_gain * y;
  }

  cd applied = u;
  if (d.delay_samples > 0) {
    applied = s(i_delay_ + d.delay_samples - 1);
    for (int k = d.delay_samples - 1; k > 0; --k) next(i_delay_ + k) = s(i_delay_ + k - 1);
    next(i_delay_) = u;
  }
  next.segment(i_plant_, n_plant_) = plant_.a * p + plant_.b * applied;
}

PlaneClosedLoop::Linear PlaneClosedLoop::linear(Broken broken, cd kap, double rc_gain) const {
  Linear l;
  l.a.resize(n_, n_);
  l.c.resize(n_);
  Eigen::VectorXcd unit = Eigen::VectorXcd::Zero(n_);
  Eigen::VectorXcd next(n_);
  cd out;
  for (Eigen::Index j = 0; j < n_; ++j) {
    unit(j) = 1.0;
    step(unit, 0.0, broken, kap, rc_gain, next, out);
    l.a.col(j) = next;
    l.c(j) = out;
    unit(j) = 0.0;
  }
  step(unit, 1.0, broken, kap, rc_gain, next, out);
  l.b = next;
  l.d = out;
  return l;
}

Eigen::MatrixXcd PlaneClosedLoop::matrix(double theta_rad) const {
  return matrix(theta_rad, design_.eps_rad_s, design_.rc_params.gain_A_per_A);
}

Eigen::MatrixXcd PlaneClosedLoop::matrix(double theta_rad, double eps_rad_s,
                                         double rc_gain_A_per_A) const {
  return linear(Broken::kNone, kappa(theta_rad, eps_rad_s), rc_gain_A_per_A).a;
}

double PlaneClosedLoop::spectral_radius(double theta_rad) const {
  return control::spectral_radius(matrix(theta_rad));
}

double PlaneClosedLoop::spectral_radius(double theta_rad, double eps_rad_s,
                                        double rc_gain_A_per_A) const {
  return control::spectral_radius(matrix(theta_rad, eps_rad_s, rc_gain_A_per_A));
}

namespace {
cd response_at(const Eigen::MatrixXcd& a, const Eigen::VectorXcd& b, const Eigen::RowVectorXcd& c,
               cd d, cd z) {
  const Eigen::MatrixXcd zi = z * Eigen::MatrixXcd::Identity(a.rows(), a.cols()) - a;
  return (c * zi.partialPivLu().solve(b))(0) + d;
}
}  // namespace

std::complex<double> PlaneClosedLoop::notch_sensitivity(double rc_gain_A_per_A) const {
  if (!design_.anf) return 1.0;
  const Linear l = linear(Broken::kNotch, 0.0, rc_gain_A_per_A);
  return -response_at(l.a, l.b, l.c, l.d, rotation_);
}

std::complex<double> PlaneClosedLoop::stiffness_sensitivity() const {
  if (!design_.gcm) return 0.0;
  const Linear l = linear(Broken::kTarget, kappa(design_.theta_rad, design_.eps_rad_s),
                          design_.rc_params.gain_A_per_A);
  return -response_at(l.a, l.b, l.c, l.d, rotation_);
}

std::complex<double> PlaneClosedLoop::memory_read_response(cd z) const {
  cd r = 0.0;
  for (const Harmonic& h : harmonics_) r += h.g / (1.0 - h.rho / z);
  return r;
}

Eigen::VectorXd balance(Eigen::MatrixXcd& a) {
  // Parlett-Reinsch, powers of two: a similar matrix, better-conditioned eigenvalues.
  const Eigen::Index n = a.rows();
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(n);
  for (int sweep = 0; sweep < 30; ++sweep) {
    bool done = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double col = a.col(i).cwiseAbs().sum() - std::abs(a(i, i));
      const double row = a.row(i).cwiseAbs().sum() - std::abs(a(i, i));
      if (col == 0.0 || row == 0.0) continue;
      double c = col;
      double r = row;
      double f = 1.0;
      while (c < r / 2.0) {
        c *= 2.0;
        r /= 2.0;
        f *= 2.0;
      }
      while (c >= r * 2.0) {
        c /= 2.0;
        r *= 2.0;
        f /= 2.0;
      }
      if (c + r < 0.95 * (col + row)) {
        done = false;
        a.col(i) *= f;
        a.row(i) /= f;
        scale(i) *= f;
      }
    }
    if (done) break;
  }
  return scale;
}

double spectral_radius(Eigen::MatrixXcd a) {
  (void)balance(a);
  const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(a, false);
  if (es.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace ambd::control
