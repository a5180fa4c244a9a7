#include "daemon/sim/report_windows.hpp"

#include <algorithm>
#include <cmath>

#include "control/dsp/decibel.hpp"
#include "control/dsp/signal_stats.hpp"
#include "control/dsp/spectrum.hpp"

namespace ambd::sim {

WindowRecorders::WindowRecorders(const Scenario& s, long steps, std::size_t signal_count) {
  for (const auto& w : s.windows) {
    Recorder r;
    r.first_k = std::lround(std::ceil(w.from_s * s.control_rate_hz));
    r.last_k = std::min(steps - 1, std::lround(std::floor(w.to_s * s.control_rate_hz)));
    r.samples.assign(signal_count, {});
    for (auto& v : r.samples) v.reserve(static_cast<std::size_t>(r.last_k - r.first_k + 1));
    recorders_.push_back(std::move(r));
  }
}

bool WindowRecorders::wanted(long k) const noexcept {
  for (const Recorder& r : recorders_) {
    if (k >= r.first_k && k <= r.last_k) return true;
  }
  return false;
}

void WindowRecorders::record(long k, std::span<const double> row, double speed_hz) {
  for (Recorder& r : recorders_) {
    if (k < r.first_k || k > r.last_k) continue;
    for (std::size_t i = 0; i < row.size(); ++i) r.samples[i].push_back(row[i]);
    r.speed_sum_hz += speed_hz;
  }
}

std::vector<WindowResult> WindowRecorders::results(const Scenario& s,
                                                   const std::vector<std::string>& names) const {
  std::vector<WindowResult> out_all;
  const double Ts = s.control_period_s();
  for (std::size_t wi = 0; wi < s.windows.size(); ++wi) {
    const ReportWindow& w = s.windows[wi];
    const Recorder& r = recorders_[wi];
    WindowResult out;
    out.name = w.name;
    out.from_s = w.from_s;
    out.to_s = w.to_s;
    out.orders = w.harmonics;
    // The harmonics' base is the mean rotor speed over the samples of the window.
    const long n = static_cast<long>(r.samples.empty() ? 0 : r.samples[0].size());
    out.rotor_hz = n > 0 ? r.speed_sum_hz / static_cast<double>(n) : 0.0;
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto& x = r.samples[i];
      const std::string& name = names[i];
      out.peak[name] = control::peak_abs(x);
      out.rms[name] = control::rms(x);
      out.mean[name] = control::mean(x);
      const control::SignalRange extremes = control::range(x);
      out.min[name] = extremes.min;
      out.max[name] = extremes.max;
      double step = 0.0;
      for (std::size_t j = 1; j < x.size(); ++j) step = std::max(step, std::abs(x[j] - x[j - 1]));
      out.max_step[name] = step;
      if (w.step_response && w.step_response->signal == name) {
        out.step_spec = w.step_response;
        out.step =
            control::step_response_figures(x, Ts, w.step_response->target, w.step_response->band);
      }
      if (!w.harmonics.empty()) {
        const control::HarmonicAmplitudes h =
            control::harmonics(x, s.control_rate_hz, out.rotor_hz, w.harmonics);
        for (std::size_t o = 0; o < w.harmonics.size(); ++o) {
          out.harmonics_db[name][w.harmonics[o]] = control::db(h.components[o].amplitude);
        }
      }
    }
    out_all.push_back(std::move(out));
  }
  return out_all;
}

}  // namespace ambd::sim
