#pragma once
// The sampled plane model a compound controller's harmonic loop is analysed on: the design's
// linearised plant channel and the controller's design as the analysis reads it. One place
// builds it, for `ambd analyze --harmonic` (daemon/sim/harmonic_analysis.hpp) and for the live
// gain-change validation (live_param_validation.hpp). Analysis time: allocates, throws.
#include <string>
#include <vector>

#include "control/controllers/controller.hpp"
#include "control/design/harmonic_stability.hpp"
#include "control/plant/plant.hpp"

namespace ambd::daemon {

/// One rotor mode of a two-plane rotor (control/design/modal_reduction.hpp): its channel at each
/// speed (the gyroscopic coupling makes it depend on the speed) and the compound controller's
/// design as the mode sees it (its notch phase, G_cm's bearing mix).
struct HarmonicMode {
  std::string name;        ///< "translational", "conical"
  std::string key_prefix;  ///< of its keys in the schedule file: "" or "conical_"
  control::HarmonicDesign design;
  control::PlantAtSpeed plant_at;
};

/// The plane model of a scenario. One bearing plane (2 axes): its plant's first axis sampled at
/// the control rate (the plane must be isotropic and decoupled) and its compound controller's
/// design with the scenario's computation delay; modes empty. Two planes (4 axes): the
/// translational and the conical mode (plant and design are the translational mode's, at rest).
struct HarmonicModel {
  std::string scenario;
  control::SampledAxisPlant plant;
  control::HarmonicDesign design;
  std::vector<HarmonicMode> modes;
  [[nodiscard]] bool modal() const noexcept { return !modes.empty(); }
};

/// The plane model of a compound controller on its plant, sampled at ts_s with delay_samples of
/// computation delay; label names it in errors. Throws config::ConfigError if the plant has no
/// linearisation, is coupled or anisotropic (one plane), is not mirror-symmetric or its
/// linearisation not affine in the speed (two planes), or the controller is not a compound
/// controller (with modal_notch on two planes).
[[nodiscard]] HarmonicModel harmonic_model(const plant::Plant& plant,
                                           const control::Controller& controller, int delay_samples,
                                           double ts_s, const std::string& label);

}  // namespace ambd::daemon
