#pragma once
// Reading an `ambd simulate` report's harmonic levels: one window's level, the convergence
// series ("conv_NNN" windows) and when a level is held from.
#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace ambd::test {

inline const char* const kForceOrders[] = {"1", "3", "5"};

inline double level(const nlohmann::json& rep, const std::string& window, const std::string& signal,
                    const char* order) {
  return rep.at("windows").at(window).at("harmonics_db").at(signal).at(order).get<double>();
}

inline double enable_time(const nlohmann::json& rep) {
  for (const auto& e : rep.at("events")) {
    if (e.at("type") == "command" && e.at("command") == "enable_compensation") {
      return e.at("t_s").get<double>();
    }
  }
  return -1.0;
}

/// The convergence series "conv_NNN", in time order: (window end, level) of one harmonic.
inline std::vector<std::pair<double, double>> series(const nlohmann::json& rep,
                                                     const std::string& signal, const char* order) {
  std::vector<std::pair<double, double>> out;
  for (const auto& [name, w] : rep.at("windows").items()) {
    if (name.rfind("conv_", 0) != 0) continue;
    out.emplace_back(w.at("to_s").get<double>(),
                     w.at("harmonics_db").at(signal).at(order).get<double>());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// End of the first window after which every window's level is <= bound (1e9: never).
inline double held_after(const std::vector<std::pair<double, double>>& s, double bound) {
  std::size_t j = s.size();
  while (j > 0 && s[j - 1].second <= bound) --j;
  return j < s.size() ? s[j].first : 1e9;
}

/// The level "converged" means being within 3 dB of: the series' last window, or kSettleFloorDb
/// if that is deeper. A harmonic the calibrated runout table removes exactly (3x and 5x of
/// model A: their only source is sensor runout) ends near -120 dB re 1 N, where the last dB are
/// rounding, not convergence; tools/paper_a_table.py uses the same floor (SETTLE_FLOOR_DB).
inline constexpr double kSettleFloorDb = -100.0;
inline double settle_bound_db(const std::vector<std::pair<double, double>>& s) {
  return (s.back().second > kSettleFloorDb ? s.back().second : kSettleFloorDb) + 3.0;
}

}  // namespace ambd::test
