// Fuzz target: a parameter change as the web layer takes it (the shared JSON reader) merged
// into the persisted set (daemon::ParamStore::persist, RFC 7386) and read back from its file
// as the next start would. A change that is not an object is refused (std::invalid_argument)
// and nothing is written; an object's merge leaves no null anywhere, is idempotent (the same
// patch again changes nothing), and the file holds exactly the set persist returned.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "daemon/config/json_reader.hpp"
#include "daemon/records/param_store.hpp"

namespace {

bool has_null(const nlohmann::json& j) {
  if (j.is_null()) return true;
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (has_null(v)) return true;
    }
  }
  return false;  // arrays are values: a null inside one is data (RFC 7386)
}

std::filesystem::path store_file() {
  const std::filesystem::path shm = "/dev/shm";
  const std::filesystem::path dir =
      (std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path()) /
      ("ambd_fuzz_merge_patch_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir / "params.json";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = store_file();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  nlohmann::json change;
  try {
    change = ambd::config::parse_json(text, "request body").root;
  } catch (const ambd::config::ConfigError&) {
    return 0;  // malformed JSON: the reader says where
  }
  std::filesystem::remove(file);
  ambd::daemon::ParamStore store(file);
  // A base to merge into: the persisted set the daemon had, with nested sections.
  (void)store.persist({{"pid", {{"kp", 1.5}, {"limits", {{"max_A", 2}}}}}, {"k_rc", 0.01}});
  const nlohmann::json before = store.params();
  if (!change.is_object()) {
    try {
      (void)store.persist(change);
    } catch (const std::invalid_argument&) {
      if (store.params() != before || ambd::daemon::ParamStore(file).params() != before) {
        std::abort();  // a refused change changed something
      }
      return 0;
    }
    std::abort();  // a non-object was taken
  }
  const nlohmann::json merged = store.persist(change);
  if (!merged.is_object() || has_null(merged)) std::abort();
  if (store.persist(change) != merged) std::abort();  // RFC 7386: idempotent
  const ambd::daemon::ParamStore reloaded(file);
  if (!reloaded.loaded_from_file() || reloaded.params() != merged) std::abort();
  return 0;
}
