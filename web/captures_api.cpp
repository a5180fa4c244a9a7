#include "web/captures_api.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <system_error>
#include <utility>

#include "daemon/records/trip_capture.hpp"
#include "web/api_response.hpp"
#include "web/capture_inbox.hpp"

namespace ambd::web {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kList = "/api/v1/captures";
constexpr std::string_view kOne = "/api/v1/captures/";
constexpr std::string_view kRing = "/api/v1/capture";

bool digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// The whole regular file at path, not following a symlink; nothing if it is not one.
std::optional<std::string> read_regular_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::string content;
  struct stat st {};
  bool ok = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
  if (ok) content.reserve(static_cast<std::size_t>(st.st_size));
  char buf[65536];
  while (ok) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = n == 0;
      break;
    }
    content.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  if (!ok) return std::nullopt;
  return content;
}

ApiResponse csv(std::string body, const std::string& file_name) {
  return ApiResponse{200,
                     "text/csv; charset=utf-8",
                     std::move(body),
                     {{"Content-Disposition", "attachment; filename=\"" + file_name + "\""}}};
}

ApiResponse list_response(const fs::path& dir) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const CaptureFile& f : list_captures(dir)) {
    list.push_back(
        {{"name", f.name}, {"size_bytes", f.size_bytes}, {"time", f.time}, {"reason", f.reason}});
  }
  return json_response(200, {{"count", list.size()}, {"captures", list}});
}

ApiResponse file_response(const fs::path& dir, std::string_view name) {
  if (!parse_capture_name(name)) {
    return error(400, "not a capture name: \"" + std::string(name) +
                          "\" (names as GET /api/v1/captures lists them: "
                          "trip-<UTC time>-<reason>.csv)");
  }
  const auto listed = list_captures(dir);
  const bool known = std::any_of(listed.begin(), listed.end(),
                                 [&](const CaptureFile& f) { return f.name == name; });
  std::optional<std::string> content;
  if (known) content = read_regular_file(dir / std::string(name));
  if (!content) return error(404, "no such capture: " + std::string(name));
  return csv(std::move(*content), std::string(name));
}

/// seconds=S within (0, max_s]; the why otherwise.
std::optional<double> seconds_of(std::string_view query, double max_s, std::string& why) {
  char limit[32];
  std::snprintf(limit, sizeof limit, "%g", max_s);
  why = std::string("seconds: must be a number of seconds in (0, ") + limit +
        "] (the capture ring holds the newest " + limit + " s)";
  const auto text = query_value(query, "seconds");
  if (!text || text->empty()) return std::nullopt;
  double s = 0.0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), s);
  if (ec != std::errc{} || end != text->data() + text->size()) return std::nullopt;
  if (!std::isfinite(s) || s <= 0.0 || s > max_s) return std::nullopt;
  return s;
}

void ring_response(const CaptureSource& source, const std::vector<std::string>& axis_names,
                   std::string_view query, const Api::Respond& respond, const Defer& defer) {
  if (source.ring == nullptr) return respond(error(503, "this daemon keeps no capture ring"));
  std::string why;
  const auto seconds = seconds_of(query, source.max_seconds_s, why);
  if (!seconds) return respond(error(400, why));
  char name[64];
  std::snprintf(name, sizeof name, "capture-latest-%gs.csv", *seconds);
  // Called on the main thread: the CSV is formatted where defer runs it, not there.
  auto on_window = [respond, defer, axis_names, file = std::string(name)](
                       std::optional<std::vector<daemon::TelemetryRecord>> records) {
    if (!records) return respond(error(503, "the daemon is stopping"));
    auto format = [respond, axis_names, file, r = std::move(*records)] {
      respond(csv(daemon::capture_csv(r, axis_names), file));
    };
    if (defer) return defer(std::move(format));
    format();
  };
  if (!source.ring->post(*seconds, std::move(on_window))) {
    respond(error(503, "the daemon is stopping, or 4 capture requests wait already: try again"));
  }
}

}  // namespace

std::optional<CaptureFile> parse_capture_name(std::string_view name) {
  // trip-YYYYMMDDTHHMMSS.mmmZ-reason.csv (capture_file_name)
  constexpr std::string_view kPrefix = "trip-", kSuffix = ".csv";
  constexpr std::size_t kTime = 20;  // YYYYMMDDTHHMMSS.mmmZ
  if (name.size() < kPrefix.size() + kTime + 2 + kSuffix.size() || !name.starts_with(kPrefix) ||
      !name.ends_with(kSuffix)) {
    return std::nullopt;
  }
  const std::string_view t = name.substr(kPrefix.size(), kTime);
  if (!digits(t.substr(0, 8)) || t[8] != 'T' || !digits(t.substr(9, 6)) || t[15] != '.' ||
      !digits(t.substr(16, 3)) || t[19] != 'Z' || name[kPrefix.size() + kTime] != '-') {
    return std::nullopt;
  }
  const std::string_view reason = name.substr(
      kPrefix.size() + kTime + 1, name.size() - kPrefix.size() - kTime - 1 - kSuffix.size());
  if (!std::all_of(reason.begin(), reason.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
      })) {
    return std::nullopt;
  }
  CaptureFile f;
  f.name = std::string(name);
  f.time = std::string(t.substr(0, 4)) + "-" + std::string(t.substr(4, 2)) + "-" +
           std::string(t.substr(6, 2)) + "T" + std::string(t.substr(9, 2)) + ":" +
           std::string(t.substr(11, 2)) + ":" + std::string(t.substr(13, 2)) + "." +
           std::string(t.substr(16, 3)) + "Z";
  f.reason = std::string(reason);
  return f;
}

std::vector<CaptureFile> list_captures(const fs::path& dir) {
  std::vector<CaptureFile> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    auto f = parse_capture_name(it->path().filename().string());
    std::error_code e;
    if (!f || !it->is_regular_file(e) || it->is_symlink(e)) continue;
    f->size_bytes = it->file_size(e);
    if (e) continue;  // gone meanwhile
    out.push_back(std::move(*f));
  }
  std::sort(out.begin(), out.end(), [](const CaptureFile& a, const CaptureFile& b) {
    return a.time != b.time ? a.time < b.time : a.name < b.name;
  });
  return out;
}

bool serve_captures(const CaptureSource& source, const std::vector<std::string>& axis_names,
                    std::string_view path, std::string_view query, const Api::Respond& respond,
                    const Defer& defer) {
  if (path == kList) {
    respond(list_response(source.dir));
  } else if (path.starts_with(kOne) && path.size() > kOne.size()) {
    respond(file_response(source.dir, path.substr(kOne.size())));
  } else if (path == kRing) {
    ring_response(source, axis_names, query, respond, defer);
  } else {
    return false;
  }
  return true;
}

}  // namespace ambd::web
