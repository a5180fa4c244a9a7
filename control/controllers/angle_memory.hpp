#pragma once
// The memory of a plug-in repetitive controller, indexed by ROTOR ANGLE instead of sample count.
//
// Why: a delay line of N = T/Ts samples must round N when the rotor period is not a whole
// number of samples (230 Hz at 10 kHz: N = 43.48), and then its internal model sits beside the
// harmonics instead of on them: no suppression at all (shared/reference/model-check REPORT.md
// A6.3); linear interpolation of the delay recovers only 20/12/5 dB at 1x/3x/5x. Here one
// revolution is NBins bins of the unwrapped rotor angle; the memory follows the rotor, so its
// delay is exactly one revolution at any speed, and a speed change needs no resampling.
//
// Write: each stored sample (angle theta_k, value v_k) is one node of a Lagrange polynomial
// through the last WriteTaps samples (in unwrapped angle, so uneven spacing from a changing
// speed is exact); the bins between the two middle nodes are set from it. The bins therefore lag
// the newest sample by WriteTaps/2 - 1 samples; reads never need them sooner (below).
// Read: cubic Lagrange over four bins (NBins = 256: error at most 4e-6 of the amplitude at 5x,
// 2e-5 at 7x).
//
// Each pass through the memory (write, then read one revolution later) multiplies harmonic h
// by a gain G_h slightly below 1, from the write interpolation over samples (the read's over
// 256 bins is ~1e-5 and below up to 7x). At constant speed "one revolution back" lies at the
// same fraction mu* = ceil(N) - N between stored samples for every sample (N samples per
// revolution), so G_h is the Lagrange interpolator's gain at mu*: exactly 1 at integer N, worst
// at half-integer N. At 230 Hz and 10 kHz (N = 43.48, mu* = 0.52, almost the worst case),
// 1 - |G_h| and the internal model's harmonic gain 1/|1 - a_f G_h| with a_f = 0.999 are, at
// 1x / 3x / 5x / 7x:
//     WriteTaps = 2 (linear): 2.6e-3 / 2.3e-2 / 6.4e-2 / 0.13    gain  278 /  41 /  15 /   8
//     WriteTaps = 4 (cubic):  1.0e-5 / 8.1e-4 / 6.1e-3 / 2.3e-2  gain  990 / 552 / 141 /  43
//     WriteTaps = 6:          4.4e-8 / 3.1e-5 / 6.4e-4 / 4.5e-3  gain 1000 / 970 / 610 / 184
//     WriteTaps = 8:          2.0e-10/ 1.3e-6 / 7.0e-5 / 9.2e-4  gain 1000 / 999 / 935 / 521
// The default is 8; around 400 Hz (N = 25) its worst case is 1000 / 911 / 179 / 21. The phase
// of G_h is below 1e-4 rad (zero at mu* = 0 and 0.5), far inside the internal-model peaks'
// width (1 - a_f |G_h| rad), so the peaks stay on the harmonics. The tests measure these gains.
//
// Two-deep bins: every bin keeps its latest value and the one before, each with the revolution
// it was written in. A read "one revolution ago" at angle phi takes, per bin, the value written
// in the revolution it asks for. Without this, at low speed (more samples than bins per
// revolution, below fs / NBins revolutions per second) the read stencil would reach bins the
// writer has already refreshed in this revolution and mix this revolution's values into "one
// revolution ago". Reads from -pi to +pi around "one revolution ago" are always served.
//
// The repetitive controller's internal model is accumulate():
//     v_k = a_f * v(theta_k - 2 pi) + e_k,   stored at theta_k,
// i.e. e / (1 - a_f e^{-T s}) with T one revolution (whatever the speed), a_f the forgetting
// factor (REPORT.md A5 and A6.2: a_f ~ 0.999 keeps the RC's 1x model from fighting the notch and
// stops noise from piling up in a marginal mode). Its output stage reads previous(lead):
//     v(theta_k + lead - 2 pi) = e^{-(T - T1) s} v   with lead = T1 Omega = N1 Ts Omega,
// which is the corrected numerator e^{-(T - T1) s} of paper A eq (10) (REPORT.md A1). G_f, Q and
// K_rc are applied outside this class (Q outside the 1 - e^{-Ts} loop, REPORT.md A6.2).
//
// Rules for speed changes and angle glitches:
// - A speed change of any size needs nothing: a waveform learnt at one speed is read back at
//   the same angles at the new one. (Whether it is still the right waveform is the controller's
//   business: an unbalance response changes with speed and is re-learnt at the loop's rate.)
// - The angle must advance by more than kMinAdvanceRad and less than half a revolution per
//   stored sample (it is unwrapped from those increments). A sample that does not (standstill,
//   reverse rotation, jitter backwards) is not stored: the memory holds, held() counts it, and
//   accumulate() returns a_f * v at the last stored angle + e_k.
// - A discontinuity of the angle signal (re-indexing, a sensor fault) must be followed by
//   resync(): the history restarts at the next sample and the bins are kept. Without it a
//   forward jump of less than half a revolution is taken as fast motion and the bins it spans
//   are interpolated across it, wrong for one revolution.
// - Below fs / NBins revolutions per second the bins sample the signal at their angles: content
//   above harmonic NBins / 2 aliases (low-pass it first if that matters).
// Non-finite inputs are rejected (state unchanged, counted); nothing non-finite is returned.
//
// Fixed capacity (std::array), no allocation; everything but construction is real-time safe.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace ambd::control {

template <std::size_t NBins = 256, std::size_t WriteTaps = 8>
class AngleMemory {
  static_assert(NBins >= 8, "at least 8 bins per revolution");
  static_assert(WriteTaps >= 2 && WriteTaps <= 8 && WriteTaps % 2 == 0,
                "WriteTaps: 2 (linear), 4 (cubic), 6 or 8");

 public:
  static constexpr double kBinRad = 2.0 * std::numbers::pi / static_cast<double>(NBins);
  static constexpr double kMinAdvanceRad = 1e-9;

  /// Throws std::invalid_argument unless 0 <= forgetting <= 1.
  explicit AngleMemory(double forgetting = 0.999) {
    if (!set_forgetting(forgetting)) {
      throw std::invalid_argument("AngleMemory: forgetting must be in [0, 1]");
    }
    reset();
  }

  [[nodiscard]] static constexpr std::size_t bins() noexcept { return NBins; }
  [[nodiscard]] static constexpr std::size_t write_taps() noexcept { return WriteTaps; }

  /// Real-time safe: the internal model. Returns v_k = a_f * previous(0) + input and stores it
  /// at angle_rad (any real; only its value modulo 2 pi matters). A non-finite input or angle is
  /// rejected (nothing stored, the last value returned); a held sample (angle not advancing)
  /// returns a_f * previous(0) + input without storing it.
  double accumulate(double angle_rad, double input) noexcept {
    if (!std::isfinite(angle_rad) || !std::isfinite(input)) {
      ++rejected_;
      return last_output_;
    }
    const bool advanced = push_angle(angle_rad);
    const double remembered = forgetting_ * previous(0.0);
    double v = remembered + input;
    if (!std::isfinite(v)) {  // overflow near the double range: forget this input
      ++rejected_;
      v = remembered;
    }
    if (advanced) store_newest(v);
    last_output_ = v;
    return v;
  }

  /// Real-time safe: stores value at angle_rad, without the recursion.
  void write(double angle_rad, double value) noexcept {
    if (!std::isfinite(angle_rad) || !std::isfinite(value)) {
      ++rejected_;
      return;
    }
    if (push_angle(angle_rad)) store_newest(value);
  }

  /// Real-time safe: the value stored one revolution before the newest stored sample's angle,
  /// plus offset_rad: v(theta_k + offset - 2 pi). offset_rad is clamped to [-pi, pi]; the RC's
  /// lead is offset = N1 Ts Omega > 0. 0 before the first sample.
  [[nodiscard]] double previous(double offset_rad) const noexcept {
    if (count_ == 0 || !std::isfinite(offset_rad)) return 0.0;
    const double offset = std::clamp(offset_rad, -std::numbers::pi, std::numbers::pi);
    const double target = phi_[count_ - 1] + offset - 2.0 * std::numbers::pi;
    return read_bins(target, true);
  }

  /// Real-time safe: the memory's latest content at angle_rad (what one revolution of writes
  /// has left there), without regard to when it was written. For display and tests.
  [[nodiscard]] double at(double angle_rad) const noexcept {
    if (!std::isfinite(angle_rad)) return 0.0;
    return read_bins(wrap_2pi(angle_rad), false);
  }

  /// Real-time safe: all bins to zero, history cleared (counts kept).
  void reset() noexcept {
    cur_.fill(0.0);
    old_.fill(0.0);
    stamp_.fill(kNever);
    old_stamp_.fill(kNever);
    count_ = 0;
    rev_ = 0;
    written_to_ = 0.0;
    last_output_ = 0.0;
  }

  /// Real-time safe: history cleared, bins kept. Call after a discontinuity of the angle. The
  /// next sample starts a new revolution: what the bins hold counts as written before it.
  void resync() noexcept {
    if (count_ > 0) ++rev_;
    count_ = 0;
  }

  /// Real-time safe: a_f in [0, 1]; refused (false) otherwise.
  bool set_forgetting(double forgetting) noexcept {
    if (!(forgetting >= 0.0 && forgetting <= 1.0)) return false;
    forgetting_ = forgetting;
    return true;
  }
  [[nodiscard]] double forgetting() const noexcept { return forgetting_; }

  /// Samples rejected as non-finite.
  [[nodiscard]] std::uint64_t rejected() const noexcept { return rejected_; }
  /// Samples not stored because the angle did not advance as required.
  [[nodiscard]] std::uint64_t held() const noexcept { return held_; }

 private:
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min() / 2;
  static constexpr double kTwoPi = 2.0 * std::numbers::pi;

  static double wrap_2pi(double a) noexcept {
    if (a >= 0.0 && a < kTwoPi) return a;  // a wrapped encoder angle, the usual case
    a = std::fmod(a, kTwoPi);
    if (a < 0.0) a += kTwoPi;
    if (a >= kTwoPi) a = 0.0;
    return a;
  }

  // Bin j of the unwrapped grid relative to revolution rev_: index in the ring and revolution
  // (floor division; a mask and an arithmetic shift when NBins is a power of two).
  static std::size_t ring_index(std::int64_t j) noexcept {
    if constexpr (std::has_single_bit(NBins)) {
      return static_cast<std::size_t>(j & static_cast<std::int64_t>(NBins - 1));
    } else {
      const auto n = static_cast<std::int64_t>(NBins);
      return static_cast<std::size_t>(((j % n) + n) % n);
    }
  }
  std::int64_t revolution_of(std::int64_t j) const noexcept {
    if constexpr (std::has_single_bit(NBins)) {
      return rev_ + (j >> std::countr_zero(NBins));
    } else {
      const auto n = static_cast<std::int64_t>(NBins);
      return rev_ + (j - static_cast<std::int64_t>(ring_index(j))) / n;
    }
  }

  // Appends the angle as the newest node (value set by store_newest). False if the sample is
  // held: no forward advance in (kMinAdvanceRad, pi).
  bool push_angle(double angle_rad) noexcept {
    const double a = wrap_2pi(angle_rad);
    if (count_ == 0) {
      phi_[0] = a;
      written_to_ = a;
      count_ = 1;
      return true;
    }
    const double last = phi_[count_ - 1];
    // a and last are both in [0, 2 pi): one turn at most brings the step into [-pi, pi).
    double step = a - last;
    if (step < -std::numbers::pi) step += kTwoPi;
    if (step >= std::numbers::pi) step -= kTwoPi;
    if (!(step > kMinAdvanceRad) || step >= std::numbers::pi) {
      ++held_;
      return false;
    }
    double phi = last + step;
    if (phi >= kTwoPi) {  // a new revolution: keep every angle relative to its start
      ++rev_;
      for (std::size_t m = 0; m < count_; ++m) phi_[m] -= kTwoPi;
      written_to_ -= kTwoPi;
      phi -= kTwoPi;
    }
    if (count_ == WriteTaps) {
      for (std::size_t m = 1; m < WriteTaps; ++m) {
        phi_[m - 1] = phi_[m];
        val_[m - 1] = val_[m];
      }
      --count_;
    }
    phi_[count_] = phi;
    ++count_;
    return true;
  }

  void store_newest(double v) noexcept {
    val_[count_ - 1] = v;
    if (count_ == WriteTaps) write_segment();
  }

  // Sets the bins in (written_to_, middle node] from the Lagrange polynomial through the nodes:
  // bin value = sum_m w_m val_m, the weights w_m = prod_{q != m} (x - x_q) / (x_m - x_q)
  // depending on the node angles alone. The axes of one controller store at the same angles in
  // the same period, so the last segment's weights are kept (write_plan(), per thread and
  // template instance) and reused when the nodes and the segment's start match bit for bit: a
  // pure cache, a miss computes what a hit would have given. With the cheaper angle wrapping in
  // push_angle it makes the 4-axis compound step about a fifth cheaper (BM_CompoundController-
  // Step4Axes: 1.13 against 1.45 us median, side by side in one run, ci build).
  void write_segment() noexcept {
    const double end = phi_[WriteTaps / 2];
    const auto j_first = static_cast<std::int64_t>(std::floor(written_to_ / kBinRad)) + 1;
    const auto j_end = static_cast<std::int64_t>(std::floor(end / kBinRad));
    if (j_first <= j_end) {
      const auto bins = static_cast<std::size_t>(j_end - j_first + 1);
      WritePlan& plan = write_plan();
      if (bins > kMaxPlanBins) {
        // Only a first segment after a (re)start spans more than one step: in pieces, uncached.
        plan.from = std::numeric_limits<double>::quiet_NaN();
        for (std::size_t done = 0; done < bins; done += kMaxPlanBins) {
          const std::int64_t j = j_first + static_cast<std::int64_t>(done);
          const std::size_t n = std::min(kMaxPlanBins, bins - done);
          fill_weights(j, n, plan.weight);
          apply_weights(j, n, plan.weight);
        }
      } else {
        if (plan.from != written_to_ || plan.phi != phi_) {
          fill_weights(j_first, bins, plan.weight);
          plan.from = written_to_;
          plan.phi = phi_;
        }
        apply_weights(j_first, bins, plan.weight);
      }
    }
    written_to_ = end;
  }

  static constexpr std::size_t kMaxPlanBins = NBins / 2 + 1;  // one step is under half a turn
  struct WritePlan {
    std::array<double, WriteTaps> phi{};
    double from = std::numeric_limits<double>::quiet_NaN();  // matches nothing until filled
    std::array<std::array<double, WriteTaps>, kMaxPlanBins> weight{};
  };
  static WritePlan& write_plan() noexcept {
    static thread_local WritePlan plan;
    return plan;
  }

  // The weights of bins j_first .. j_first + n - 1 (n <= kMaxPlanBins) for the present nodes.
  void fill_weights(std::int64_t j_first, std::size_t n,
                    std::array<std::array<double, WriteTaps>, kMaxPlanBins>& w) const noexcept {
    std::array<double, WriteTaps> inv_denominator{};  // 1 / prod_{q != m} (x_m - x_q)
    for (std::size_t m = 0; m < WriteTaps; ++m) {
      double d = 1.0;
      for (std::size_t q = 0; q < WriteTaps; ++q) {
        if (q != m) d *= phi_[m] - phi_[q];
      }
      inv_denominator[m] = 1.0 / d;
    }
    for (std::size_t b = 0; b < n; ++b) {
      const double x = static_cast<double>(j_first + static_cast<std::int64_t>(b)) * kBinRad;
      // prod_{q != m} (x - x_q) by prefix and suffix products.
      std::array<double, WriteTaps> prefix{};
      double p = 1.0;
      for (std::size_t m = 0; m < WriteTaps; ++m) {
        prefix[m] = p;
        p *= x - phi_[m];
      }
      double suffix = 1.0;
      for (std::size_t m = WriteTaps; m-- > 0;) {
        w[b][m] = prefix[m] * suffix * inv_denominator[m];
        suffix *= x - phi_[m];
      }
    }
  }

  void apply_weights(std::int64_t j_first, std::size_t n,
                     const std::array<std::array<double, WriteTaps>, kMaxPlanBins>& w) noexcept {
    for (std::size_t b = 0; b < n; ++b) {
      double value = 0.0;
      for (std::size_t m = WriteTaps; m-- > 0;) value += w[b][m] * val_[m];
      const std::int64_t j = j_first + static_cast<std::int64_t>(b);
      store_bin(ring_index(j), revolution_of(j), value);
    }
  }

  void store_bin(std::size_t i, std::int64_t revolution, double value) noexcept {
    if (!std::isfinite(value)) value = 0.0;  // only an overflowing interpolation gets here
    if (stamp_[i] != revolution) {
      old_[i] = cur_[i];
      old_stamp_[i] = stamp_[i];
      stamp_[i] = revolution;
    }
    cur_[i] = value;
  }

  // The value of bin j: as written in its own revolution if `as_of_revolution`, else latest.
  double bin_value(std::int64_t j, bool as_of_revolution) const noexcept {
    const std::size_t i = ring_index(j);
    if (!as_of_revolution) return cur_[i];
    const std::int64_t want = revolution_of(j);
    if (stamp_[i] <= want) return cur_[i];  // written then (or not since: the latest there is)
    return old_stamp_[i] <= want ? old_[i] : 0.0;  // refreshed since: the one before
  }

  // Cubic Lagrange over bins j0-1 .. j0+2 at x (relative angle if as_of_revolution, else the
  // absolute wrapped angle with rev_ irrelevant).
  double read_bins(double x, bool as_of_revolution) const noexcept {
    const double u = x / kBinRad;
    const double fl = std::floor(u);
    const auto j0 = static_cast<std::int64_t>(fl);
    const double mu = u - fl;
    const double wm1 = -mu * (mu - 1.0) * (mu - 2.0) / 6.0;
    const double w0 = (mu + 1.0) * (mu - 1.0) * (mu - 2.0) / 2.0;
    const double w1 = -(mu + 1.0) * mu * (mu - 2.0) / 2.0;
    const double w2 = (mu + 1.0) * mu * (mu - 1.0) / 6.0;
    return wm1 * bin_value(j0 - 1, as_of_revolution) + w0 * bin_value(j0, as_of_revolution) +
           w1 * bin_value(j0 + 1, as_of_revolution) + w2 * bin_value(j0 + 2, as_of_revolution);
  }

  std::array<double, NBins> cur_{};
  std::array<double, NBins> old_{};
  std::array<std::int64_t, NBins> stamp_{};
  std::array<std::int64_t, NBins> old_stamp_{};

  // History: the last WriteTaps stored samples, oldest first, angles unwrapped relative to the
  // start of revolution rev_ (the newest is in [0, 2 pi)).
  std::array<double, WriteTaps> phi_{};
  std::array<double, WriteTaps> val_{};
  std::size_t count_ = 0;
  std::int64_t rev_ = 0;
  double written_to_ = 0.0;  // bins up to this relative angle are written

  double forgetting_ = 0.999;
  double last_output_ = 0.0;
  std::uint64_t rejected_ = 0;
  std::uint64_t held_ = 0;
};

}  // namespace ambd::control
