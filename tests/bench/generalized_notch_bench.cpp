// One period of Herzog's generalized notch filter (1x, 3x, 5x, full 4 x 4 gain matrices
// interpolated over speed) on four axes, and of the whole PID + GNF controller built from
// config/controllers/generalized_notch_paper_a_rotor.json, at 200 Hz:
//   build/release/tests/bench/ambd_bench --benchmark_filter=GeneralizedNotch
#include <array>
#include <cmath>
#include <complex>
#include <memory>
#include <numbers>

#include <benchmark/benchmark.h>

#include "control/controllers/generalized_notch.hpp"
#include "control/controllers/generalized_notch_controller.hpp"
#include "daemon/config/controller_factory.hpp"
#include "daemon/config/json_reader.hpp"
#include "tests/repo_path.hpp"

namespace ambd::control {
namespace {

constexpr double kTs = 1e-4;
constexpr int kSamples = 50;  // one revolution at 200 Hz

std::array<Measurement, kSamples> revolution(double speed_hz) {
  std::array<Measurement, kSamples> rev{};
  for (int k = 0; k < kSamples; ++k) {
    const double phase = 2.0 * std::numbers::pi * speed_hz * k * kTs;
    Measurement& m = rev[static_cast<std::size_t>(k)];
    // A slowly changing speed, so that the gains are interpolated every period.
    m.speed_hz = speed_hz + 1e-3 * k;
    m.angle_rad = std::fmod(phase, 2.0 * std::numbers::pi);
    for (std::size_t a = 0; a < 4; ++a) {
      const double shift = static_cast<double>(a);
      m.displacement_m[a] = 1.3e-6 * std::cos(phase + shift) + 0.16e-6 * std::sin(3.0 * phase);
      m.current_A[a] = 0.18 * std::cos(phase + shift + 0.4) + 0.03 * std::cos(5.0 * phase);
    }
  }
  return rev;
}

void BM_GeneralizedNotchStep4Axes(benchmark::State& state) {
  GeneralizedNotchParams p;
  p.axes = 4;
  p.dt_s = kTs;
  GeneralizedNotchTable table(4, 3, 5.0, 2.0, 200);
  for (std::size_t i = 0; i < table.points(); ++i) {
    for (std::size_t o = 0; o < 3; ++o) {
      GnfMatrix m{};
      for (std::size_t r = 0; r < 4; ++r) {
        for (std::size_t c = 0; c < 4; ++c) {
          m[r * kMaxAxes + c] = std::polar(r == c ? 1.0 : 0.1, 0.01 * static_cast<double>(i + o));
        }
      }
      table.set(i, o, m);
    }
  }
  GeneralizedNotch gnf(p, std::move(table));
  const auto rev = revolution(200.0);
  AxisArray out{};
  std::size_t k = 0;
  for (auto _ : state) {
    const Measurement& m = rev[k];
    GnfErrors e{};
    for (std::size_t o = 0; o < 3; ++o) e[o] = m.current_A;
    gnf.step(e, m.angle_rad, m.speed_hz, out);
    benchmark::DoNotOptimize(out);
    k = k + 1 == kSamples ? 0 : k + 1;
  }
}
BENCHMARK(BM_GeneralizedNotchStep4Axes);

void BM_GeneralizedNotchControllerStep4Axes(benchmark::State& state) {
  const config::JsonSource src = config::load_json_file(
      ambd::test::repo_path("config/controllers/generalized_notch_paper_a_rotor.json"));
  config::ObjectReader r(src, src.root, "");
  std::unique_ptr<Controller> base = config::make_controller(r, 4, kTs);
  auto* c = dynamic_cast<GeneralizedNotchController*>(base.get());
  (void)c->enable_compensation();
  const auto rev = revolution(200.0);
  const AxisArray ref{};
  AxisArray out{};
  std::size_t k = 0;
  std::size_t revolutions = 0;
  for (auto _ : state) {
    c->step(rev[k], ref, out);
    benchmark::DoNotOptimize(out);
    k = k + 1 == kSamples ? 0 : k + 1;
    // The measurements are not a closed loop (the current does not follow the command), so the
    // coefficients wind up; restart them every 20 revolutions, before the health limit trips.
    if (k == 0 && ++revolutions % 20 == 0) {
      c->disable_compensation();
      (void)c->enable_compensation();
    }
  }
  if (!c->compensating()) state.SkipWithError("dropped to PID during the run");
}
BENCHMARK(BM_GeneralizedNotchControllerStep4Axes);

}  // namespace
}  // namespace ambd::control
