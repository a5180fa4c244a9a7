#pragma once
// The dashboard's files (web/ui, built into an asset root): GET / is the root's index.html,
// GET /assets/NAME one of its assets. A request names a file under the root or nothing:
// "..", ".", empty or hidden segments, a backslash or a NUL (also percent-encoded), and a
// file that resolves (symlinks followed) outside the root are refused, never read.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "web/api.hpp"

namespace ambd::web {

/// What a request path names under the asset root.
struct StaticTarget {
  int status = 200;        ///< 200, or 400 (malformed path) / 404 (no such dashboard file)
  std::string why;         ///< for an error
  std::string relative;    ///< "index.html", "assets/app-X.js": decoded, checked segments
  bool immutable = false;  ///< under assets/: names carry a content hash, cached for a year
};

/// The file path (percent-decoded, split into segments) that request path names, without
/// touching the file system; "/" is index.html, and only "/assets/..." besides.
[[nodiscard]] StaticTarget static_target(std::string_view path);

/// The Content-Type for a file name, by its extension (application/octet-stream if unknown).
[[nodiscard]] std::string content_type_for(std::string_view file_name);

/// The answer to method on path from the asset root: the file with its type and caching
/// headers; 400, 404 (also for a file that resolves outside the root), or 405 (not GET).
[[nodiscard]] ApiResponse serve_static(const std::filesystem::path& root, std::string_view method,
                                       std::string_view path);

/// The default web.ui_dir, found from the running binary (/proc/self/exe): a build folder's
/// web/ui/dist beside it (a dev run of build/<preset>/ambd), else ../share/ambd/ui (installed
/// in /usr/bin: /usr/share/ambd/ui). Nothing of the build is compiled in.
[[nodiscard]] std::filesystem::path default_ui_dir();

}  // namespace ambd::web
