#pragma once
// Reading a plant parameter file (config/plants/*.json) and what may change it: overrides
// from the plant section and disturbances from a scenario. Shared by every model's factory.
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "control/plant/runout.hpp"
#include "daemon/config/json_reader.hpp"

namespace ambd::daemon {

/// One numeric parameter of a model: its key in the file, the unit the file must state for
/// it (exactly: "mm" where "m" is expected is an error, not a silent factor of 1000), and
/// its allowed range.
struct ParamSpec {
  std::string_view key;
  std::string_view unit;
  config::Range range;
};

/// The numbers of a parameter file after overrides and disturbances, in the file's units.
struct PlantParamSet {
  std::string file;  ///< the resolved path, for messages
  std::map<std::string, double, std::less<>> values;
  std::vector<plant::RunoutHarmonic> runout;  ///< phases in rad

  /// The value of a key the spec table declared (a missing one is a programming error:
  /// throws std::logic_error).
  [[nodiscard]] double at(std::string_view key) const;
};

/// A path written inside a config or scenario file (from): as written if absolute, else
/// relative to the folder of that file (from.name), so that a config finds the files it names
/// wherever it is installed and whatever the working directory. Text parsed from memory has
/// no folder: its relative paths stay relative to the working directory. Paths given on the
/// command line are used as given (relative to the working directory).
[[nodiscard]] std::string resolve_config_path(const config::JsonSource& from,
                                              const std::string& path);

/// Loads {"model": model, "description": "...", "params": {key: {"value", "unit", "source"}}}.
/// Every key of specs is required, with its exact unit and a non-empty source; with
/// with_runout, the key "runout" too, its value a runout list (see read_runout) with unit
/// "m, deg". Unknown keys, a wrong unit or a different model throw ConfigError with
/// file:line.
[[nodiscard]] PlantParamSet load_plant_params(const std::string& path, std::string_view model,
                                              std::span<const ParamSpec> specs, bool with_runout);

/// Applies {"<key>": number, ...}: each key must be one of specs (checked against its
/// range); anything else throws ConfigError naming the key and its line.
void apply_overrides(config::ObjectReader& overrides, std::span<const ParamSpec> specs,
                     PlantParamSet& set);

/// Reads [{"order": k >= 1, "amplitude_m": >= 0, "phase_deg": any}, ...], at most
/// plant::kMaxRunoutHarmonics entries; phases are returned in rad.
[[nodiscard]] std::vector<plant::RunoutHarmonic> read_runout(const config::ArrayReader& list);

/// Applies a scenario's disturbances section on top of the parameter file:
///   "unbalance": {"eccentricity_m", "phase_deg"} (with_couple: also
///                 "couple_eccentricity_m", "couple_phase_deg"); keys left out keep the
///                 file's values;
///   "runout": [...] replaces the file's list (an empty list: no runout);
///   "noise": {"rms_m", "current_rms_A"}; keys left out keep the file's values.
/// Writes the keys eccentricity, unbalance_phase, couple_eccentricity, couple_phase,
/// noise_rms, current_noise_rms of set (phases in deg, as in the file). Unknown keys throw.
void apply_disturbances(config::ObjectReader& disturbances, bool with_couple, PlantParamSet& set);

}  // namespace ambd::daemon
