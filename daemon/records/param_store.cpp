#include "daemon/records/param_store.hpp"

#include <stdexcept>
#include <string>

#include "daemon/config/json_reader.hpp"
#include "daemon/records/atomic_file.hpp"
#include "daemon/records/state_file.hpp"

namespace ambd::daemon {
namespace {

constexpr const char* kFormat = "ambd-params-1";

}  // namespace

ParamStore::ParamStore(std::filesystem::path file) : file_(std::move(file)) {
  loaded_ = read_state_file(
      file_, "the parameters", kFormat,
      "the persisted parameters are corrupt; refusing to start rather than drop them: restore "
      "the file, or move it aside",
      [&](config::ObjectReader& r) {
        const nlohmann::json& params = r.raw("params");
        if (!params.is_object()) r.fail("params", "must be an object");
        params_ = params;
      });
}

nlohmann::json ParamStore::params() const {
  const std::lock_guard lock(mutex_);
  return params_;
}

nlohmann::json ParamStore::persist(const nlohmann::json& change) {
  if (!change.is_object()) throw std::invalid_argument("parameter change must be a JSON object");
  const std::lock_guard lock(mutex_);
  nlohmann::json next = params_;
  next.merge_patch(change);
  const nlohmann::json file = {{"format", kFormat}, {"params", next}};
  write_file_atomically(file_, file.dump(2) + "\n");
  params_ = std::move(next);
  return params_;
}

}  // namespace ambd::daemon
