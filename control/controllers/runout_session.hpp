#pragma once
// The runout-calibration commands of a compensating controller (CompensationControl): the
// stored table, the slow-roll estimator, and whether a calibration runs. One object so that
// every controller that subtracts runout handles start, finish and load the same way.
//
// Everything after construction is real-time safe.
#include <cstddef>
#include <limits>
#include <span>

#include "control/controllers/runout_calibration.hpp"
#include "control/dsp/axes.hpp"

namespace ambd::control {

class RunoutSession {
 public:
  /// Throws std::invalid_argument as RunoutTable and RunoutEstimator do.
  RunoutSession(std::size_t axes, std::span<const int> orders,
                const RunoutEstimatorParams& calibration)
      : table_(axes, orders), estimator_(calibration, table_) {}

  /// Starts a calibration (the caller drops its compensation first). False without orders.
  bool start() noexcept {
    if (table_.order_count() == 0) return false;
    estimator_.reset();
    calibrating_ = true;
    return true;
  }
  /// Ends it: if the estimate has settled (RunoutEstimator::settled()) the last revolution's
  /// average becomes the table; otherwise the table stays as it was and the result is false
  /// (calibrate longer). False if none was running.
  bool finish() noexcept {
    if (!calibrating_) return false;
    calibrating_ = false;
    last_change_ = estimator_.revolution_change();
    if (!estimator_.settled()) return false;
    table_ = estimator_.revolution_average();
    table_.set_valid(true);
    return true;
  }
  /// The last finished calibration's revolution_change() (infinity before one).
  [[nodiscard]] double last_change() const noexcept { return last_change_; }
  /// Installs a stored table with the same axes and orders. False (nothing changed) otherwise.
  bool load(const RunoutTable& table) noexcept {
    if (table.axes() != table_.axes() || table.order_count() != table_.order_count()) {
      return false;
    }
    for (std::size_t i = 0; i < table.order_count(); ++i) {
      if (table.order(i) != table_.order(i)) return false;
    }
    table_ = table;
    table_.set_valid(true);
    return true;
  }
  /// During a calibration: the estimator's step, displacement minus its estimate into blind_m.
  void calibrate(double angle_rad, const AxisArray& displacement_m, AxisArray& blind_m) noexcept {
    estimator_.step(angle_rad, displacement_m, blind_m);
  }
  /// Forgets a running calibration's progress (the table is kept: calibration data).
  void reset() noexcept {
    estimator_.reset();
    calibrating_ = false;
  }

  [[nodiscard]] bool calibrating() const noexcept { return calibrating_; }
  [[nodiscard]] const RunoutTable& table() const noexcept { return table_; }

 private:
  RunoutTable table_;
  RunoutEstimator estimator_;
  bool calibrating_ = false;
  double last_change_ = std::numeric_limits<double>::infinity();
};

}  // namespace ambd::control
