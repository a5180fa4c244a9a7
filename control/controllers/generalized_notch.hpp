#pragma once
// Generalized notch filter (GNF) of Herzog, Bleuler, Vuillemin and Mohler, "Generalized notch
// filters for unbalance and harmonic vibration suppression in active magnetic bearings" (IEEE
// TCST 4(5), 1996): the published comparison method for paper A's compound controller.
//
// For each harmonic order h (angle-locked to the rotor: phi the measured rotor angle) and every
// axis a, a complex Fourier coefficient c_{h,a} is injected into the loop at the controller
// output and adapted from an error signal e (current, force or displacement, per order):
//     u_a  = sum_h Re(c_{h,a} e^{j h phi}),
//     c_h <- c_h - eps_h Ts T_h(Omega) d_h,     d_{h,a} = 2 e_a e^{-j h phi}      (vector over
//     axes).
// d_h averages to E_h, the phasor of e at h Omega (e = Re(E_h e^{j h phi}) + ...). With the loop
// closed, E_h = G_h C_h + D_h, G_h the axes x axes response from the injection to the error at
// z = e^{j h Omega Ts} (generalized_notch_design.hpp) and D_h the disturbance's share, so the
// averaged dynamics are C_h' = -eps_h T_h (G_h C_h + D_h). Herzog's choice T_h = G_h^-1 makes them
// C_h' = -eps_h (C_h + G_h^-1 D_h): every order and axis direction converges at rate eps_h
// [1/s] to the coefficient that zeroes E_h, decoupled and at any speed, because T follows the
// speed (a table over speed, interpolated). With a model error G_true = G (I + Delta) the modes
// are -eps_h eig(I + Delta): stable while they keep a positive real part (about 90 deg of phase
// error in the single-axis case). set_phase() rotates every T_h by e^{j theta} to test that.
//
// As a whole this is an LTI filter from e to u (a complex resonator per order at +h Omega whose
// mirror at -h Omega comes from taking the real part); its DC and cross-order responses are of
// order eps_h / (h Omega) and leave the harmonic zeros exact.
//
// Reverse rotation (speed < 0): phi decreases, the harmonic sits at -h |Omega| and the table's
// matrix is conjugated (a real loop: G(-j w) = conj G(j w)).
//
// Real-time safe after construction: step(), reset(), set_phase() never allocate. A sample with
// a non-finite error, angle or speed changes no state and the output is the last one; nothing
// non-finite leaves.
#include <array>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "control/dsp/axes.hpp"

namespace ambd::control {

inline constexpr std::size_t kMaxGnfOrders = 4;

/// An axes x axes complex matrix, row-major in a kMaxAxes x kMaxAxes array (unused entries 0).
using GnfMatrix = std::array<std::complex<double>, kMaxAxes * kMaxAxes>;

/// The error each order's coefficients are adapted from, per axis (entries past the axes unused).
using GnfErrors = std::array<AxisArray, kMaxGnfOrders>;

/// What an order's coefficients drive to zero.
enum class GnfObjective { kCurrent, kForce, kDisplacement };

/// T_h(speed) on a uniform speed grid speed_i = first_hz + i * step_hz, i < points, every order.
/// Built at analysis time (allocates); lookup() is real-time safe.
class GeneralizedNotchTable {
 public:
  GeneralizedNotchTable() = default;
  /// Throws std::invalid_argument unless axes in 1..kMaxAxes, orders in 1..kMaxGnfOrders,
  /// first_hz >= 0 and step_hz > 0 finite, points >= 1. All matrices start at zero.
  GeneralizedNotchTable(std::size_t axes, std::size_t orders, double first_hz, double step_hz,
                        std::size_t points);

  /// Analysis time: the matrix of order index o at grid point i. Throws std::invalid_argument on
  /// a bad index or a non-finite entry.
  void set(std::size_t point, std::size_t order_index, const GnfMatrix& t);
  [[nodiscard]] const GnfMatrix& at(std::size_t point, std::size_t order_index) const {
    return matrices_.at(point * orders_ + order_index);
  }

  /// Real-time safe: T of order index o at |speed_hz|, linear in speed between grid points and
  /// held beyond the ends.
  void lookup(double speed_hz, std::size_t order_index, GnfMatrix& out) const noexcept;

  [[nodiscard]] std::size_t axes() const noexcept { return axes_; }
  [[nodiscard]] std::size_t orders() const noexcept { return orders_; }
  [[nodiscard]] std::size_t points() const noexcept { return points_; }
  [[nodiscard]] double first_hz() const noexcept { return first_hz_; }
  [[nodiscard]] double step_hz() const noexcept { return step_hz_; }
  [[nodiscard]] double speed_hz(std::size_t point) const noexcept {
    return first_hz_ + static_cast<double>(point) * step_hz_;
  }

 private:
  std::size_t axes_ = 0;
  std::size_t orders_ = 0;
  double first_hz_ = 0.0;
  double step_hz_ = 1.0;
  std::size_t points_ = 0;
  std::vector<GnfMatrix> matrices_;  // point-major: [point * orders + order]
};

struct GeneralizedNotchParams {
  std::size_t axes = 2;
  double dt_s = 1e-4;
  std::vector<int> orders{1, 3, 5};  ///< harmonic orders, distinct, 1..32 (construction only)
  std::vector<double> eps_rad_s{50.0, 50.0, 50.0};  ///< per order, >= 0; eps * dt_s <= 0.05
};

/// Why the parameters cannot be used, or an empty view if they can.
[[nodiscard]] std::string_view generalized_notch_problem(const GeneralizedNotchParams& p) noexcept;

class GeneralizedNotch {
 public:
  /// Throws std::invalid_argument with the reason from generalized_notch_problem(), or if the
  /// table's axes or orders differ from the parameters'.
  GeneralizedNotch(const GeneralizedNotchParams& params, GeneralizedNotchTable table);

  /// Real-time safe: one period. error[o][a] the error of order index o on axis a, measured at
  /// this sample; angle_rad the rotor angle, speed_hz the measured speed (signed). Writes the
  /// injection of every axis into out_A (entries past the axes 0), computed from the coefficients
  /// before this sample's update.
  void step(const GnfErrors& error, double angle_rad, double speed_hz, AxisArray& out_A) noexcept;

  /// Real-time safe: coefficients and output to zero (the phase and the rejected count kept).
  void reset() noexcept;
  /// Real-time safe: every T_h is used as e^{j theta} T_h from the next step (Herzog's T is the
  /// exact inverse, theta 0; a phase error study). False (nothing changed) if not finite.
  bool set_phase(double theta_rad) noexcept;

  [[nodiscard]] std::size_t orders() const noexcept { return orders_; }
  [[nodiscard]] int order(std::size_t o) const noexcept { return order_[o]; }
  /// c_{h,a}: the injected phasor of order index o on axis a, u = Re(c e^{j h phi}).
  [[nodiscard]] std::complex<double> coefficient(std::size_t o, std::size_t axis) const noexcept {
    return c_[o][axis];
  }
  /// Largest |c| over orders and axes (the health signal's input).
  [[nodiscard]] double largest_coefficient() const noexcept;
  [[nodiscard]] const AxisArray& output_A() const noexcept { return out_; }
  [[nodiscard]] const GeneralizedNotchTable& table() const noexcept { return table_; }
  [[nodiscard]] const GeneralizedNotchParams& params() const noexcept { return params_; }
  [[nodiscard]] std::uint64_t rejected() const noexcept { return rejected_; }

 private:
  void refresh_gains(double speed_hz) noexcept;

  GeneralizedNotchParams params_;
  GeneralizedNotchTable table_;
  std::size_t axes_;
  std::size_t orders_;
  std::array<int, kMaxGnfOrders> order_{};
  std::array<double, kMaxGnfOrders> eps_ts_{};
  std::array<std::array<std::complex<double>, kMaxAxes>, kMaxGnfOrders> c_{};
  // The per-sample gains -eps Ts e^{j theta} T_h at the speed they were interpolated for.
  std::array<GnfMatrix, kMaxGnfOrders> gain_{};
  double gain_speed_hz_ = -1.0;
  bool gain_valid_ = false;
  std::complex<double> phase_{1.0, 0.0};
  AxisArray out_{};
  std::uint64_t rejected_ = 0;
};

}  // namespace ambd::control
