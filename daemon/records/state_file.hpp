#pragma once
// The daemon's small state files (the persistent counters, the persisted parameters): JSON with
// a "format" key, read whole at start-up. A file that is there but cannot be read or is corrupt
// stops the start (a ConfigError, exit 2) rather than being dropped: the counts and parameters
// in it are the machine's history. Not real-time safe.
#include <filesystem>
#include <string>
#include <system_error>

#include "daemon/config/json_reader.hpp"
#include "daemon/records/atomic_file.hpp"

namespace ambd::daemon {

/// Reads path if it exists (false if not): read(r) gets an ObjectReader on the root whose
/// "format" has been checked against format, and then r.finish() runs. A read error throws
/// ConfigError "<path>: cannot read <holds>: <why>"; a corrupt file the reader's ConfigError
/// (file and key) followed by " (<if_corrupt>)", which says what the operator can do.
template <class Read>
bool read_state_file(const std::filesystem::path& path, const char* holds, const char* format,
                     const char* if_corrupt, Read&& read) {
  std::string text;
  try {
    if (!read_whole_file(path, text)) return false;
  } catch (const std::system_error& e) {
    throw config::ConfigError(path.string() + ": cannot read " + holds + ": " + e.what());
  }
  try {
    const config::JsonSource src = config::parse_json(text, path.string());
    config::ObjectReader r(src, src.root, "");
    if (r.string("format") != format) r.fail("format", std::string("must be \"") + format + "\"");
    read(r);
    r.finish();
  } catch (const config::ConfigError& e) {
    throw config::ConfigError(std::string(e.what()) + " (" + if_corrupt + ")");
  }
  return true;
}

}  // namespace ambd::daemon
