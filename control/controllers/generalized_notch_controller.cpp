#include "control/controllers/generalized_notch_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace ambd::control {
namespace {

const GeneralizedNotchControllerParams& checked(const GeneralizedNotchControllerParams& p) {
  if (p.notch.axes != p.axes || p.notch.dt_s != p.dt_s || p.calibration.dt_s != p.dt_s) {
    throw std::invalid_argument(
        "GeneralizedNotchController: the notch's or calibration's axes or dt_s differ");
  }
  if (p.objectives.size() != p.notch.orders.size()) {
    throw std::invalid_argument("GeneralizedNotchController: one objective per order");
  }
  if (p.axes != 2 && p.axes != 4) {
    throw std::invalid_argument("GeneralizedNotchController: axes must be 2 or 4");
  }
  if (!(std::isfinite(p.k_x_N_m) && std::isfinite(p.k_i_N_A) && p.k_i_N_A != 0.0 &&
        std::isfinite(p.bearing_mix_own) && std::isfinite(p.bearing_mix_other))) {
    throw std::invalid_argument("GeneralizedNotchController: design stiffnesses or bearing mix");
  }
  if (!(p.coefficient_limit_A > 0.0) || !(p.min_speed_hz > 0.0) || !std::isfinite(p.min_speed_hz)) {
    throw std::invalid_argument(
        "GeneralizedNotchController: coefficient_limit_A and min_speed_hz must be > 0");
  }
  return p;
}

}  // namespace

GeneralizedNotchController::GeneralizedNotchController(
    const GeneralizedNotchControllerParams& params, GeneralizedNotchTable table)
    : params_(checked(params)),
      pid_(params.axes, params.pid, params.dt_s),
      gnf_(params.notch, std::move(table)),
      runout_(params.axes, params.runout_orders, params.calibration) {
  if (!pid_.set_bias(params.bias_A)) {
    throw std::invalid_argument("GeneralizedNotchController: bias_A");
  }
  reset();
}

void GeneralizedNotchController::reset() noexcept {
  pid_.reset();
  gnf_.reset();
  runout_.reset();
  diverged_ = false;
  fell_back_ = false;
  fade_.clear();
  suspended_ = false;
  compensating_ = params_.compensating_at_start;
  last_command_A_.fill(0.0);
  injection_A_.fill(0.0);
  fade_.clear();
}

bool GeneralizedNotchController::enable_compensation() noexcept {
  if (runout_.calibrating()) return false;
  if (!compensating_) {
    gnf_.reset();
    compensating_ = true;
    suspended_ = false;
  }
  diverged_ = false;
  fell_back_ = false;
  return true;
}

void GeneralizedNotchController::disable_compensation() noexcept {
  // The PID always saw the raw displacement: its state is current, only the injection leaves.
  if (compensating_ && !suspended_) {
    pid_.track(last_command_A_);
    fade_.hold(injection_A_);
  }
  compensating_ = false;
  suspended_ = false;
  gnf_.reset();
  injection_A_ = AxisArray{};
}

void GeneralizedNotchController::fade_compensation(double weight) noexcept {
  // disable_compensation() made the PID continue from the whole last command; the fade rebases
  // it to its own part at the first call.
  fade_.set_weight(weight, pid_, last_command_A_, params_.axes);
}

bool GeneralizedNotchController::start_runout_calibration() noexcept {
  if (params_.runout_orders.empty()) return false;
  disable_compensation();
  return runout_.start();
}

bool GeneralizedNotchController::finish_runout_calibration() noexcept {
  return runout_.finish();
}

bool GeneralizedNotchController::load_runout_table(const RunoutTable& table) noexcept {
  return runout_.load(table);
}

bool GeneralizedNotchController::set_notch_theta(double theta_rad) noexcept {
  return gnf_.set_phase(theta_rad);
}

CompensationStatus GeneralizedNotchController::compensation_status() const noexcept {
  CompensationStatus s;
  s.compensating = compensating_;
  s.suspended = compensating_ && suspended_;
  s.calibrating = runout_.calibrating();
  s.runout_valid = runout_.table().valid();
  s.diverged = diverged_;
  s.fell_back = fell_back_;
  return s;
}

void GeneralizedNotchController::step(const Measurement& measurement,
                                      const AxisArray& position_ref_m,
                                      AxisArray& current_ref_A) noexcept {
  const std::size_t n = params_.axes;
  if (compensating_) {
    const bool slow = !(std::abs(measurement.speed_hz) >= params_.min_speed_hz);
    if (slow && !suspended_) {
      pid_.track(last_command_A_);
      gnf_.reset();
    }
    suspended_ = slow;
  }
  const bool active = compensating_ && !suspended_;

  Measurement seen = measurement;
  if (runout_.calibrating()) {
    runout_.calibrate(measurement.angle_rad, measurement.displacement_m, seen.displacement_m);
  }
  AxisArray u{};
  pid_.step(seen, position_ref_m, u);
  if (!compensating_) fade_.add_to(u, n);

  if (active) {
    // The true displacement as far as it is known: sensed minus the calibrated runout.
    AxisArray x = measurement.displacement_m;
    if (runout_.table().valid() && std::isfinite(measurement.angle_rad)) {
      AxisArray r;
      runout_.table().evaluate(measurement.angle_rad, r);
      for (std::size_t a = 0; a < n; ++a) x[a] -= r[a];
    }
    GnfErrors e{};
    for (std::size_t o = 0; o < gnf_.orders(); ++o) {
      for (std::size_t a = 0; a < n; ++a) {
        switch (params_.objectives[o]) {
          case GnfObjective::kCurrent:
            e[o][a] = measurement.current_A[a];
            break;
          case GnfObjective::kDisplacement:
            e[o][a] = x[a];
            break;
          case GnfObjective::kForce: {
            const double xb =
                n == 4 ? params_.bearing_mix_own * x[a] + params_.bearing_mix_other * x[(a + 2) % 4]
                       : x[a];
            e[o][a] = params_.k_i_N_A * measurement.current_A[a] + params_.k_x_N_m * xb;
            break;
          }
        }
      }
    }
    AxisArray injection{};
    gnf_.step(e, measurement.angle_rad, measurement.speed_hz, injection);
    for (std::size_t a = 0; a < n; ++a) u[a] += injection[a];
    injection_A_ = injection;
    if (gnf_.largest_coefficient() > params_.coefficient_limit_A) diverged_ = true;
  }

  const double limit = params_.pid.output_limit_A;
  for (std::size_t a = 0; a < kMaxAxes; ++a) {
    const double v = a < n ? pid_.bounded_command(a, u[a], limit) : 0.0;
    current_ref_A[a] = v;
    last_command_A_[a] = v;
  }

  if (active && diverged_ && params_.fallback_on_divergence) {
    disable_compensation();
    fell_back_ = true;
  }
}

}  // namespace ambd::control
