#include "web/static_files.hpp"

#include <fstream>
#include <sstream>
#include <system_error>

namespace ambd::web {
namespace {

namespace fs = std::filesystem;

// The largest file served (the bundle is ~100 KiB): a stray big file in the root is refused
// rather than read into memory.
constexpr std::uintmax_t kMaxFileBytes = 8u * 1024u * 1024u;

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/// Percent-decoding; nothing if a '%' is not followed by two hex digits.
std::optional<std::string> percent_decode(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    if (i + 2 >= s.size()) return std::nullopt;
    const int hi = hex_digit(s[i + 1]);
    const int lo = hex_digit(s[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return out;
}

StaticTarget refuse(int status, std::string why) {
  return StaticTarget{status, std::move(why), "", false};
}

ApiResponse error_response(int status, const std::string& why) {
  nlohmann::ordered_json body{{"error", why}};
  return ApiResponse{
      status,
      "application/json",
      body.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n",
      {}};
}

/// Whether path lies strictly inside root (both canonical: no "..", no symlinks).
bool inside(const fs::path& root, const fs::path& path) {
  auto r = root.begin();
  auto p = path.begin();
  for (; r != root.end(); ++r, ++p) {
    if (p == path.end() || *r != *p) return false;
  }
  return p != path.end();
}

}  // namespace

StaticTarget static_target(std::string_view path) {
  if (path == "/" || path == "/index.html") return StaticTarget{200, "", "index.html", false};
  constexpr std::string_view kAssets = "/assets/";
  if (path.substr(0, kAssets.size()) != kAssets) {
    return refuse(404, "no such resource: " + std::string(path));
  }
  const auto decoded = percent_decode(path.substr(kAssets.size()));
  if (!decoded) return refuse(400, "malformed percent-encoding in the path");
  std::string relative = "assets";
  std::string_view rest = *decoded;
  for (;;) {
    const std::size_t slash = rest.find('/');
    const std::string_view segment = rest.substr(0, slash);
    // Empty ("//", an absolute path after the prefix), "." and ".." (also as %2e%2e), hidden
    // files: none names a dashboard file.
    if (segment.empty() || segment.front() == '.') {
      return refuse(400, "path segment \"" + std::string(segment) + "\" not allowed");
    }
    if (segment.find_first_of(std::string_view("\\\0", 2)) != std::string_view::npos) {
      return refuse(400, "backslash or NUL in the path");
    }
    relative += '/';
    relative += segment;
    if (slash == std::string_view::npos) break;
    rest.remove_prefix(slash + 1);
  }
  return StaticTarget{200, "", relative, true};
}

std::string content_type_for(std::string_view file_name) {
  struct Type {
    std::string_view extension;
    std::string_view type;
  };
  static constexpr Type kTypes[] = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".ico", "image/x-icon"},
      {".woff2", "font/woff2"},
      {".txt", "text/plain; charset=utf-8"},
  };
  for (const Type& t : kTypes) {
    if (file_name.size() >= t.extension.size() &&
        file_name.substr(file_name.size() - t.extension.size()) == t.extension) {
      return std::string(t.type);
    }
  }
  return "application/octet-stream";
}

ApiResponse serve_static(const fs::path& root, std::string_view method, std::string_view path) {
  const StaticTarget target = static_target(path);
  if (target.status != 200) return error_response(target.status, target.why);
  if (method != "GET") {
    ApiResponse r = error_response(
        405, std::string(method) + " not allowed on " + std::string(path) + " (allowed: GET)");
    r.headers.emplace_back("Allow", "GET");
    return r;
  }
  std::error_code ec;
  const fs::path canonical_root = fs::canonical(root, ec);
  if (ec) {
    return error_response(404, "the dashboard is not installed (web.ui_dir " + root.string() +
                                   ": " + ec.message() + ")");
  }
  // canonical() follows every symlink: a link that leads out of the root is refused here.
  const fs::path file = fs::canonical(canonical_root / target.relative, ec);
  if (ec || !inside(canonical_root, file) || !fs::is_regular_file(file, ec)) {
    return error_response(404, "no such resource: " + std::string(path));
  }
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec || size > kMaxFileBytes)
    return error_response(404, "no such resource: " + std::string(path));
  std::ifstream in(file, std::ios::binary);
  std::ostringstream body;
  body << in.rdbuf();
  if (!in) return error_response(404, "no such resource: " + std::string(path));
  ApiResponse r{200, content_type_for(target.relative), std::move(body).str(), {}};
  // index.html names the hashed assets of one build: always revalidated, so a new build shows
  // at the next load; the assets themselves never change under their names.
  r.headers.emplace_back("Cache-Control",
                         target.immutable ? "public, max-age=31536000, immutable" : "no-cache");
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
  if (!target.immutable) {
    r.headers.emplace_back("Content-Security-Policy",
                           "default-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' "
                           "data: blob:; connect-src 'self'; frame-ancestors 'none'");
  }
  return r;
}

fs::path default_ui_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "/usr/share/ambd/ui";
  const fs::path beside = exe.parent_path() / "web" / "ui" / "dist";
  if (fs::is_directory(beside, ec)) return beside;
  return (exe.parent_path().parent_path() / "share" / "ambd" / "ui").lexically_normal();
}

}  // namespace ambd::web
