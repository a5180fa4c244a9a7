#include "control/controllers/pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ambd::control {
namespace {

bool finite_non_negative(double v) {
  return std::isfinite(v) && v >= 0.0;
}
bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

}  // namespace

std::string_view pid_gains_problem(const PidGains& gains, double ts_s) noexcept {
  if (!finite_positive(ts_s)) return "sampling period must be finite and > 0";
  if (!std::isfinite(gains.kp_A_per_m)) return "kp_A_per_m must be finite";
  if (!finite_non_negative(gains.ti_s)) return "ti_s must be finite and >= 0 (0 = no integral)";
  if (!finite_non_negative(gains.td_s)) return "td_s must be finite and >= 0";
  if (!finite_non_negative(gains.tf_s)) return "tf_s must be finite and >= 0";
  if (!(gains.output_limit_A > 0.0)) return "output_limit_A must be > 0 (infinity = no limit)";
  switch (gains.discretisation) {
    case PidDiscretisation::kBackwardEuler:
      break;
    case PidDiscretisation::kTustin:
      if (gains.td_s > 0.0 && gains.tf_s == 0.0) {
        return "Tustin derivative needs tf_s > 0 (tf_s = 0 puts its pole at z = -1)";
      }
      break;
    default:
      return "unknown discretisation";
  }
  switch (gains.derivative_on) {
    case DerivativeSource::kError:
    case DerivativeSource::kMeasurement:
      break;
    default:
      return "unknown derivative source";
  }
  return {};
}

PidGains from_discrete_paper_a(const PaperADiscretePid& paper) {
  if (!finite_positive(paper.kp)) throw std::invalid_argument("paper A PID: kp must be > 0");
  if (!finite_non_negative(paper.ki) || !finite_non_negative(paper.kd)) {
    throw std::invalid_argument("paper A PID: ki and kd must be finite and >= 0");
  }
  if (!(paper.alpha >= 0.0 && paper.alpha < 1.0)) {
    throw std::invalid_argument("paper A PID: alpha must be in [0, 1)");
  }
  if (!finite_positive(paper.ts_s) || !finite_positive(paper.input_cu_per_m) ||
      !finite_positive(paper.output_A_per_cu)) {
    throw std::invalid_argument("paper A PID: ts_s and the unit gains must be finite and > 0");
  }
  PidGains g;
  g.kp_A_per_m = paper.kp * paper.input_cu_per_m * paper.output_A_per_cu;
  // kp Ts / Ti = ki (both per-sample integral gains, in cu per cu).
  g.ti_s = paper.ki > 0.0 ? paper.kp * paper.ts_s / paper.ki : 0.0;
  // Tf/(Tf + Ts) = alpha, and kp Td/(Tf + Ts) = (1 - alpha) kd with Tf + Ts = Ts/(1 - alpha).
  g.tf_s = paper.alpha * paper.ts_s / (1.0 - paper.alpha);
  g.td_s = paper.kd * paper.ts_s / paper.kp;
  g.discretisation = PidDiscretisation::kBackwardEuler;
  g.derivative_on = DerivativeSource::kError;
  return g;
}

Pid::Pid(const PidGains& gains, double ts_s) : gains_(gains), ts_s_(ts_s) {
  const std::string_view problem = pid_gains_problem(gains, ts_s);
  if (!problem.empty()) throw std::invalid_argument("Pid: " + std::string(problem));
  compute_coefficients();
}

void Pid::compute_coefficients() noexcept {
  const double kp = gains_.kp_A_per_m;
  const double ts = ts_s_;
  const double ti = gains_.ti_s;
  const double td = gains_.td_s;
  const double tf = gains_.tf_s;
  switch (gains_.discretisation) {
    case PidDiscretisation::kBackwardEuler:
      ki0_ = ti > 0.0 ? kp * ts / ti : 0.0;
      ki1_ = 0.0;
      ad_ = tf / (tf + ts);
      bd_ = kp * td / (tf + ts);
      break;
    case PidDiscretisation::kTustin:
      ki0_ = ti > 0.0 ? kp * ts / (2.0 * ti) : 0.0;
      ki1_ = ki0_;
      ad_ = (2.0 * tf - ts) / (2.0 * tf + ts);
      bd_ = 2.0 * kp * td / (2.0 * tf + ts);
      break;
  }
}

double Pid::step(double error_m, double measurement_m) noexcept {
  const bool on_measurement = gains_.derivative_on == DerivativeSource::kMeasurement;
  if (!std::isfinite(error_m) || (on_measurement && !std::isfinite(measurement_m))) {
    ++rejected_;
    return output_A_;
  }
  const double d = on_measurement ? -measurement_m : error_m;
  const double limit = gains_.output_limit_A;

  const double p = gains_.kp_A_per_m * error_m;
  const double increment = ki0_ * error_m + ki1_ * previous_error_m_;
  const double derivative = ad_ * derivative_A_ + bd_ * (d - previous_d_m_);
  double integral = integral_A_ + increment;
  const double unclamped = p + integral + derivative;
  // Clamping anti-windup: integrate towards saturation only up to the limit, never past it.
  if (unclamped > limit && increment > 0.0) {
    integral = std::max(integral_A_, limit - p - derivative);
  } else if (unclamped < -limit && increment < 0.0) {
    integral = std::min(integral_A_, -limit - p - derivative);
  }
  const double u = p + integral + derivative;
  if (!std::isfinite(u) || !std::isfinite(integral) || !std::isfinite(derivative)) {
    ++rejected_;  // overflow: keep the last good state rather than poison it
    return output_A_;
  }

  integral_A_ = integral;
  derivative_A_ = derivative;
  previous_error_m_ = error_m;
  previous_d_m_ = d;
  saturated_ = std::abs(u) > limit;
  output_A_ = std::clamp(u, -limit, limit);
  return output_A_;
}

void Pid::track(double u_A) noexcept {
  if (!std::isfinite(u_A)) {
    ++rejected_;
    return;
  }
  const double limit = gains_.output_limit_A;
  const double target = std::clamp(u_A, -limit, limit);
  // The next step with unchanged inputs: P = kp e, D = ad D (no new difference), I += ki e.
  const double p = gains_.kp_A_per_m * previous_error_m_;
  const double derivative = ad_ * derivative_A_;
  const double increment = (ki0_ + ki1_) * previous_error_m_;
  integral_A_ = target - p - derivative - increment;
  output_A_ = target;
  saturated_ = false;
}

void Pid::reset() noexcept {
  integral_A_ = 0.0;
  derivative_A_ = 0.0;
  previous_error_m_ = 0.0;
  previous_d_m_ = 0.0;
  output_A_ = 0.0;
  saturated_ = false;
}

bool Pid::set_gains_bumpless(const PidGains& gains) noexcept {
  const double kp_before_A_per_m = gains_.kp_A_per_m;
  if (!set_gains(gains)) return false;
  if (ki0_ != 0.0 || ki1_ != 0.0) {
    integral_A_ += (kp_before_A_per_m - gains_.kp_A_per_m) * previous_error_m_;
  }
  return true;
}

bool Pid::set_gains(const PidGains& gains) noexcept {
  if (!pid_gains_problem(gains, ts_s_).empty()) return false;
  gains_ = gains;
  compute_coefficients();
  integral_A_ = std::clamp(integral_A_, -gains_.output_limit_A, gains_.output_limit_A);
  return true;
}

std::complex<double> Pid::frequency_response(double omega_rad_s) const {
  const std::complex<double> q = std::polar(1.0, -omega_rad_s * ts_s_);  // z^-1
  std::complex<double> c = gains_.kp_A_per_m;
  if (ki0_ != 0.0 || ki1_ != 0.0) c += (ki0_ + ki1_ * q) / (1.0 - q);
  if (bd_ != 0.0) c += bd_ * (1.0 - q) / (1.0 - ad_ * q);
  return c;
}

}  // namespace ambd::control
