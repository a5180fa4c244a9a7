#pragma once
// The parameters an operator may change while the daemon runs (docs/daemon.md, "Live
// parameters"): one schema for the config file's values, a scenario's controller and a live
// change. The keys are the config's own, "SECTION.KEY" with the section as in the controller
// file ("pid", "repetitive", "notch", "stiffness_compensation") or the daemon config
// ("limiter"); the ranges are the ones the config readers apply (controller_factory.cpp and
// loop_sections.cpp read them from here). Off the RT thread: a change is applied here to a copy
// (a JSON merge patch, RFC 7386), checked key by key, then by live_param_validation.hpp, and
// handed to the loop as a daemon::LoopParams.
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/controllers/controller.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/rt/loop_params.hpp"

namespace ambd::config {

/// Which keys a controller offers: the limiter always, the PID's with a PID or compound
/// controller, the harmonic ones with a compound controller.
enum class LiveParamScope { kLimiterOnly, kPid, kCompound };

struct LiveParamSpec {
  std::string key;        ///< "pid.kp_A_per_m"
  std::string unit;       ///< "A/m", "s", "1" (dimensionless)
  Range range;            ///< inclusive
  bool live = true;       ///< may change while levitated
  bool nullable = false;  ///< null is a value ("none": no limit, no override)
  LiveParamScope scope = LiveParamScope::kLimiterOnly;  ///< the least scope that offers it
  std::string doc;                                      ///< one line
};

/// Every key, in the order GET /api/v1/params lists them.
[[nodiscard]] const std::vector<LiveParamSpec>& live_param_specs();
/// The spec of key ("pid.ti_s"); throws std::out_of_range for an unknown one.
[[nodiscard]] const LiveParamSpec& live_param_spec(std::string_view key);
/// Its range: what the config readers check the same key against.
[[nodiscard]] inline Range live_param_range(std::string_view key) {
  return live_param_spec(key).range;
}

/// The operator's view of the live set (main thread): what the loop gets, and the override as
/// the operator gave it (in degrees; its band is placed around the speed when it is accepted).
struct LiveParams {
  LiveParamScope scope = LiveParamScope::kLimiterOnly;
  double control_period_s = 1e-4;
  control::LiveGains gains{};
  daemon::LimiterConfig limiter{};
  std::optional<double> theta_override_deg;
  double theta_override_band_hz = 10.0;
};

/// The set a freshly built controller and loop config run with.
[[nodiscard]] LiveParams live_params_of(const control::Controller& controller,
                                        const daemon::LimiterConfig& limiter,
                                        double control_period_s);

/// A change refused before the validator: status 400 (not JSON, unknown key, wrong type) or 422
/// (check "range": out of its range; "values": the part's own check; "levitated": not live).
class ParamError : public std::runtime_error {
 public:
  ParamError(int status, std::string key, std::string check, const std::string& why)
      : std::runtime_error(why), status_(status), key_(std::move(key)), check_(std::move(check)) {}
  [[nodiscard]] int status() const noexcept { return status_; }
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  [[nodiscard]] const std::string& check() const noexcept { return check_; }

 private:
  int status_;
  std::string key_;
  std::string check_;
};

/// base with patch merged in (a JSON object of sections of keys). levitated: keys that may not
/// change while levitated are refused if they change. Throws ParamError; base is never changed.
[[nodiscard]] LiveParams patched(const LiveParams& base, const nlohmann::json& patch,
                                 bool levitated = false);

/// {"pid": {...}, "repetitive": {...}, ...}: the keys of the set's scope.
[[nodiscard]] nlohmann::ordered_json to_json(const LiveParams& params);
/// The schema entries of the set's scope: [{"key", "unit", "min", "max", "type", "live",
/// "nullable", "doc"}] (an infinite bound is null).
[[nodiscard]] nlohmann::ordered_json schema_json(LiveParamScope scope);
/// [{"key", "old", "new"}] for every key whose value differs.
[[nodiscard]] nlohmann::ordered_json changed_json(const LiveParams& before,
                                                  const LiveParams& after);
/// The part of an accepted patch that is persisted (params.json, merged into what is there): all
/// but the theta override, which belongs to the speed it was set at.
[[nodiscard]] nlohmann::json persisted_patch(const nlohmann::json& patch);

/// What the loop takes (theta override band around speed_hz).
[[nodiscard]] daemon::LoopParams loop_params(const LiveParams& params, std::uint64_t revision,
                                             double speed_hz);

}  // namespace ambd::config
