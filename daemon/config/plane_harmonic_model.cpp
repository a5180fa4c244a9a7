#include "daemon/config/plane_harmonic_model.hpp"

#include <algorithm>
#include <stdexcept>

#include "control/controllers/compound_controller.hpp"
#include "control/design/modal_reduction.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/plant_factory.hpp"

namespace ambd::daemon {
namespace {

// The linearisation at any speed from two: the gyroscopic terms are linear in it (checked at a
// third speed), so the model need not keep the scenario's plant.
control::PlantAtSpeed modal_plant_at(const plant::Linearisable& lin, control::RotorMode mode,
                                     double ts_s) {
  const plant::LinearModel rest = lin.linearised(0.0);
  const plant::LinearModel at100 = lin.linearised(100.0);
  const plant::LinearModel at300 = lin.linearised(300.0);
  const Eigen::MatrixXd per_hz = (at100.a - rest.a) / 100.0;
  const double scale = std::max(1.0, at300.a.cwiseAbs().maxCoeff());
  if ((at300.a - rest.a - 300.0 * per_hz).cwiseAbs().maxCoeff() > 1e-9 * scale ||
      at100.b != rest.b || at100.c != rest.c || at300.b != rest.b || at300.c != rest.c) {
    throw std::invalid_argument(
        "the plant's linearisation is not affine in the speed (the modal analysis takes it from "
        "0 and 100 Hz)");
  }
  return [rest, per_hz, mode, ts_s](double speed_hz) {
    plant::LinearModel m = rest;
    m.a += speed_hz * per_hz;
    return control::sample_modal_plant(m, mode, ts_s);
  };
}

}  // namespace

HarmonicModel harmonic_model(const plant::Plant& plant, const control::Controller& controller,
                             int delay_samples, double ts_s, const std::string& label) {
  const plant::Linearisable* lin = linearisable(plant);
  if (lin == nullptr) throw config::ConfigError(label + ": this plant has no linearisation");
  const auto* cc = dynamic_cast<const control::CompoundController*>(&controller);
  if (cc == nullptr) {
    throw config::ConfigError(label + ": the harmonic analysis needs a compound controller");
  }
  HarmonicModel m;
  m.scenario = label;
  try {
    if (plant.axes() == 4) {
      using control::RotorMode;
      for (RotorMode mode : {RotorMode::kTranslational, RotorMode::kConical}) {
        HarmonicMode h;
        h.name = control::rotor_mode_name(mode);
        h.key_prefix = mode == RotorMode::kTranslational ? "" : "conical_";
        h.design = control::modal_harmonic_design(*cc, delay_samples, mode);
        h.plant_at = modal_plant_at(*lin, mode, ts_s);
        (void)h.plant_at(300.0);  // the reduction's check at speed, before any analysis
        m.modes.push_back(std::move(h));
      }
      m.plant = m.modes.front().plant_at(0.0);
      m.design = m.modes.front().design;
      return m;
    }
    const plant::LinearModel model = lin->linearised(0.0);
    control::require_isotropic_plane(model, 0, ts_s);
    m.plant = control::sample_axis_plant(model, 0, ts_s);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(label + ": " + e.what());
  }
  m.design = control::harmonic_design(*cc, delay_samples);
  return m;
}

}  // namespace ambd::daemon
