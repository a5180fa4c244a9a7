#pragma once
// Accepted parameter changes (gains set from the web API), persisted so that they survive a
// restart: <state_dir>/params.json = {"format": "ambd-params-1", "params": {...}}, rewritten
// atomically (atomic_file.hpp) on every accepted change, loaded at start. A file that cannot
// be read is an error (the daemon refuses to start, exit 2, naming it), never silently
// dropped. Thread-safe (a mutex; not for the RT thread).
#include <filesystem>
#include <mutex>

#include <nlohmann/json.hpp>

namespace ambd::daemon {

class ParamStore {
 public:
  /// Loads file if it exists. Throws config::ConfigError "file:line: ..." if it is corrupt.
  explicit ParamStore(std::filesystem::path file);

  /// The persisted parameters (an object; empty if none).
  [[nodiscard]] nlohmann::json params() const;
  [[nodiscard]] bool loaded_from_file() const noexcept { return loaded_; }
  [[nodiscard]] const std::filesystem::path& file() const noexcept { return file_; }

  /// Merges an accepted change into the set (RFC 7386 merge patch: objects merge, a null
  /// removes the key) and atomically rewrites the file; returns the new set. Throws
  /// std::invalid_argument if change is not an object, std::system_error if the file cannot
  /// be written (the set in memory is then unchanged).
  nlohmann::json persist(const nlohmann::json& change);

 private:
  std::filesystem::path file_;
  mutable std::mutex mutex_;
  nlohmann::json params_ = nlohmann::json::object();
  bool loaded_ = false;
};

}  // namespace ambd::daemon
