#pragma once
// The source tree's files for tests: shipped configs, scenarios and docs by their path in the
// repository, and a shipped JSON file ready to be changed and written elsewhere.
// AMBD_SOURCE_DIR is a definition of the test targets alone (tests/CMakeLists.txt): the daemon
// knows no source tree, a config's relative paths resolve against its own folder.
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace ambd::test {

inline std::string repo_path(const std::string& relative) {
  return (std::filesystem::path(AMBD_SOURCE_DIR) / relative).string();
}

/// A shipped config or scenario (by its path in the repository) with the files it names made
/// absolute: a relative path in a config resolves against the config's own folder, so a changed
/// copy written to a scratch folder must not keep them relative. The keys are those whose value
/// may be the path of another file (docs/scenario.md, docs/daemon.md).
inline nlohmann::json read_shipped_json(const std::string& relative) {
  const std::filesystem::path folder = std::filesystem::path(repo_path(relative)).parent_path();
  std::ifstream in(repo_path(relative));
  nlohmann::json j = nlohmann::json::parse(in);
  const auto absolute = [&folder](nlohmann::json& node, const auto& self) -> void {
    if (!node.is_object() && !node.is_array()) return;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const bool file_key =
          node.is_object() &&
          (it.key() == "params" || it.key() == "controller" || it.key() == "supervisor" ||
           it.key() == "theta_schedule" || it.key() == "plant_params" || it.key() == "table");
      if (file_key && it->is_string()) {
        const std::string value = it->get<std::string>();
        if (value.ends_with(".json") && value.front() != '/') *it = (folder / value).string();
      } else {
        self(*it, self);
      }
    }
  };
  absolute(j, absolute);
  return j;
}

}  // namespace ambd::test
