#pragma once
// The post-trip captures over the API (docs/web-api.md, "Captures"):
//   GET /api/v1/captures           the trip CSVs in the capture folder: name, size, time, reason
//   GET /api/v1/captures/{name}    one of them (text/csv); only a name the list has
//   GET /api/v1/capture?seconds=S  the newest S seconds of every signal from the trip-capture
//                                  ring (through the CaptureInbox to the main thread), as CSV
// A name is checked by its shape before anything touches the file system (no '/', no "..",
// no '%': nothing of a path), then must be a regular file there, opened without following a
// symlink: no answer ever reads outside the capture folder.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "web/api.hpp"

namespace ambd::web {

struct CaptureFile {
  std::string name;  ///< "trip-20261213T073000.123Z-zone_d.csv"
  std::uintmax_t size_bytes = 0;
  std::string time;    ///< the trip's time, ISO 8601 UTC: "2026-12-13T07:30:00.123Z"
  std::string reason;  ///< the trip's reason (docs/supervisor.md): "zone_d"
};

/// The name's parts if it has the shape of a trip capture's name (capture_file_name), else
/// nothing (size_bytes 0).
[[nodiscard]] std::optional<CaptureFile> parse_capture_name(std::string_view name);
/// The regular files in dir named as trip captures, oldest trip first (symlinks, folders and
/// anything else left out). A missing folder has none.
[[nodiscard]] std::vector<CaptureFile> list_captures(const std::filesystem::path& dir);

/// Answers path if it is one of the routes above (respond called exactly once, maybe later
/// and from the main thread) and returns true; false if path is not one of them.
bool serve_captures(const CaptureSource& source, const std::vector<std::string>& axis_names,
                    std::string_view path, std::string_view query, const Api::Respond& respond,
                    const Defer& defer);

}  // namespace ambd::web
