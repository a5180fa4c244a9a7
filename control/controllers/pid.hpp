#pragma once
// The PID position controller of one radial axis, in SI units: error in m, current reference
// in A. Ideal (ISA) form with a filtered derivative, discretised once at construction; the
// per-period step is real-time safe.
#include <complex>
#include <cstdint>
#include <limits>
#include <string_view>

namespace ambd::control {

/// How the continuous law becomes a difference equation.
enum class PidDiscretisation {
  /// s -> (1 - z^-1)/Ts. The integral sums the error including the current sample, and the
  /// derivative filter pole Tf/(Tf + Ts) lies in [0, 1) for any Tf >= 0. This is the discrete
  /// PID of paper A (see from_discrete_paper_a) and the default.
  kBackwardEuler,
  /// s -> (2/Ts)(1 - z^-1)/(1 + z^-1): trapezoidal integral, derivative pole
  /// (2Tf - Ts)/(2Tf + Ts). Needs tf_s > 0 when td_s > 0 (with Tf = 0 that pole sits at z = -1,
  /// an undamped Nyquist oscillation); for Tf < Ts/2 the pole is negative and the derivative rings.
  kTustin,
};

/// What the derivative acts on.
enum class DerivativeSource {
  /// d/dt of the error, as in both papers: a reference step kicks the output.
  kError,
  /// d/dt of minus the measurement: the same response to disturbances and to a constant
  /// reference, but a reference step (levitation ramp, bumpless changes) does not kick.
  kMeasurement,
};

/// C(s) = kp (1 + 1/(ti s) + td s/(tf s + 1)) from error [m] to current reference [A].
struct PidGains {
  double kp_A_per_m = 0.0;  ///< proportional gain; its sign sets the loop sign (finite)
  double ti_s = 0.0;        ///< integral time; 0 = no integral action
  double td_s = 0.0;        ///< derivative time; 0 = no derivative action
  double tf_s = 0.0;        ///< derivative filter time constant (0 = unfiltered, Euler only)
  /// Symmetric limit on the output, |u| <= output_limit_A; infinity = none. Set it to the
  /// amplifier's current range: the anti-windup acts at this limit.
  double output_limit_A = std::numeric_limits<double>::infinity();
  PidDiscretisation discretisation = PidDiscretisation::kBackwardEuler;
  DerivativeSource derivative_on = DerivativeSource::kError;

  friend bool operator==(const PidGains&, const PidGains&) = default;
};

/// Why gains cannot be used with sampling period ts_s, or an empty view if they can. Never
/// allocates (the text is a literal), so it is safe to call before a real-time set_gains().
[[nodiscard]] std::string_view pid_gains_problem(const PidGains& gains, double ts_s) noexcept;

/// Paper A's PID in the DSP's own units ("controller units", cu), as the reference model
/// (shared/reference/model-check/amb000_model.py) reads Table 1:
///   u = kp e + ki sum_{j<=k} e_j + D_k,  D_k = alpha D_{k-1} + (1 - alpha) kd (e_k - e_{k-1}),
/// with e the sensed displacement in cu (e = input_cu_per_m x) and the amplifier turning u into
/// a current (i = output_A_per_cu u at DC). Paper A: kp 1.5, ki 0.001, kd 35, alpha 0.005,
/// Ts 1e-4 s; the reference model takes input_cu_per_m = 4e4 (sensor 1e4 V/m times ADC 4 cu/V)
/// and output_A_per_cu = 0.5 (the 2 V/A current feedback).
struct PaperADiscretePid {
  double kp = 0.0;
  double ki = 0.0;     ///< per-sample sum gain; 0 = no integral
  double kd = 0.0;     ///< per-sample difference gain
  double alpha = 0.0;  ///< pole of the incomplete-derivative filter, [0, 1)
  double ts_s = 0.0;
  double input_cu_per_m = 0.0;   ///< sensor and ADC gain K_as
  double output_A_per_cu = 0.0;  ///< amplifier DC gain k_w
};

/// The PidGains (backward Euler, derivative on error, no limit) whose Pid reproduces
/// PaperADiscretePid sample by sample, in A per m of error:
///   kp_A_per_m = g kp with g = input_cu_per_m output_A_per_cu,
///   ti_s = kp Ts / ki,  td_s = kd Ts / kp,  tf_s = alpha Ts / (1 - alpha).
/// For paper A: kp 3e4 A/m, ti 0.15 s, td 2.33 ms, tf 0.5 us. Sign: the reference model feeds
/// back u = -C(x); here error = reference - displacement, so the same numbers give the same
/// loop. Throws std::invalid_argument if kp == 0, alpha is outside [0, 1) or a value is not
/// finite and positive where it must be.
[[nodiscard]] PidGains from_discrete_paper_a(const PaperADiscretePid& paper);

/// The coefficients of Pid's difference equation (see the class comment), for analysis that
/// needs the law as a state-space model rather than a frequency response.
struct PidDifferenceEquation {
  double kp = 0.0;
  double ki0 = 0.0;
  double ki1 = 0.0;
  double ad = 0.0;
  double bd = 0.0;
};

/// One axis of PID control, stepped once per sampling period ts_s.
///
/// Difference equation (d = e, or -x for DerivativeSource::kMeasurement):
///   P_k = kp e_k
///   I_k = I_{k-1} + ki0 e_k + ki1 e_{k-1}          (Euler: ki0 = kp Ts/Ti, ki1 = 0;
///                                                   Tustin: ki0 = ki1 = kp Ts/(2 Ti))
///   D_k = ad D_{k-1} + bd (d_k - d_{k-1})           (Euler: ad = Tf/(Tf+Ts), bd = kp Td/(Tf+Ts);
///                                                   Tustin: ad = (2Tf-Ts)/(2Tf+Ts),
///                                                   bd = 2 kp Td/(2Tf+Ts))
///   u_k = clamp(P_k + I_k + D_k, -limit, limit)
/// The integral is kept in amperes, so a change of kp or ti does not make the integral term jump.
///
/// Anti-windup (clamping): the integral may move towards saturation only as far as the point
/// where the output reaches the limit; while saturated it never grows deeper, only unwinds.
/// So the integral cannot run away under a held large error, and on release the output leaves
/// the limit at once instead of after the windup has been paid back.
///
/// NaN guard: a sample whose input (the error, and the measurement if the derivative uses it)
/// is not finite, or whose result would not be finite, changes no state; step() returns the
/// last output (0 before the first good sample) and rejected() counts it. Nothing non-finite
/// ever leaves.
///
/// reset() clears everything to zero, including the previous derivative input: the first sample
/// after a reset sees d_{-1} = 0, exactly like the reference model. For a start without a
/// derivative kick, begin with a zero error (a reference that starts at the measured position)
/// or shadow the plant with step() + track() for at least one period before engaging.
class Pid {
 public:
  /// Throws std::invalid_argument with the reason from pid_gains_problem().
  Pid(const PidGains& gains, double ts_s);

  /// Real-time safe: one period with error = reference - measurement [m]. measurement_m is used
  /// only by DerivativeSource::kMeasurement. Returns the current reference [A].
  double step(double error_m, double measurement_m) noexcept;
  /// Real-time safe: one period for a zero reference, i.e. step(error_m, -error_m); both
  /// derivative sources then give the same result.
  double step(double error_m) noexcept { return step(error_m, -error_m); }

  /// Real-time safe bumpless transfer: sets the integral so that the next step() returns u_A
  /// (clamped to the limit) if its inputs equal those of the last step(). While another source
  /// commands the amplifier, call step() every period (keeps the derivative and the previous
  /// error current; ignore its output) and then track(applied current); on switching over the
  /// PID continues from the applied current. Without integral action (ti_s = 0) the offset
  /// set here is held as a constant bias until reset(). The clamped u_A also becomes output_A(),
  /// the value held if the next sample is rejected. A non-finite u_A is ignored (counted).
  void track(double u_A) noexcept;

  /// Real-time safe: zero state (integral, derivative, previous input, last output).
  void reset() noexcept;

  /// Real-time safe gain change at a period boundary: recomputes the coefficients and keeps the
  /// state (the integral in A, so no jump from it; it is clamped into a smaller new limit).
  /// Invalid gains are refused (false) and the old ones kept; the sampling period is fixed at
  /// construction.
  bool set_gains(const PidGains& gains) noexcept;
  /// set_gains() without a step in the output: the proportional part's change at the last
  /// error, (kp - kp') e, moves into the integral, so that the new law's output at the state it
  /// takes over equals the old one's; from the next step the new gains act on the changes of the
  /// error. Without integral action (ti_s = 0) there is no state to take it: the output steps by
  /// (kp' - kp) e, as with set_gains().
  bool set_gains_bumpless(const PidGains& gains) noexcept;

  [[nodiscard]] const PidGains& gains() const noexcept { return gains_; }
  [[nodiscard]] double ts_s() const noexcept { return ts_s_; }
  /// The last output [A] (what step() returned last).
  [[nodiscard]] double output_A() const noexcept { return output_A_; }
  /// The integral term I [A].
  [[nodiscard]] double integral_A() const noexcept { return integral_A_; }
  /// The filtered derivative term D [A].
  [[nodiscard]] double derivative_A() const noexcept { return derivative_A_; }
  /// True if the last good sample was clamped to the output limit.
  [[nodiscard]] bool saturated() const noexcept { return saturated_; }
  /// Samples (and track() values) rejected as non-finite since construction.
  [[nodiscard]] std::uint64_t rejected() const noexcept { return rejected_; }

  /// The implemented discrete law from error to output at z = e^{j omega Ts}, unsaturated:
  /// kp + (ki0 + ki1 z^-1)/(1 - z^-1) + bd (1 - z^-1)/(1 - ad z^-1). With the derivative on
  /// the measurement this is the response to -measurement at a constant reference. The sampling
  /// period is the one the Pid was built with: coefficients are fixed at construction, so a
  /// response at another Ts would describe a law this object does not run. Infinite at
  /// omega = 0 with integral action.
  [[nodiscard]] std::complex<double> frequency_response(double omega_rad_s) const;
  /// The implemented difference equation's coefficients (unsaturated law).
  [[nodiscard]] PidDifferenceEquation difference_equation() const noexcept {
    return {gains_.kp_A_per_m, ki0_, ki1_, ad_, bd_};
  }

 private:
  void compute_coefficients() noexcept;

  PidGains gains_;
  double ts_s_;
  // Coefficients (see the class comment).
  double ki0_ = 0.0;
  double ki1_ = 0.0;
  double ad_ = 0.0;
  double bd_ = 0.0;
  // State.
  double integral_A_ = 0.0;
  double derivative_A_ = 0.0;
  double previous_error_m_ = 0.0;
  double previous_d_m_ = 0.0;
  double output_A_ = 0.0;
  bool saturated_ = false;
  std::uint64_t rejected_ = 0;
};

}  // namespace ambd::control
