#pragma once
// The WebSocket upgrade's Origin rule (docs/web-api.md, "Stream"): a browser page may open the
// stream only if it was served by this server (its Origin is the scheme and Host the request
// was sent to) or its origin is in web.allowed_origins; else 403. A request without an Origin
// header is not from a browser page (websocat, ambd's own clients): the token rule alone
// decides, as for every other read.
#include <string>
#include <string_view>
#include <vector>

namespace ambd::web {

/// origin: the Origin header ("" if absent); host: the Host header; tls: the request came over
/// TLS (the page's scheme is then https).
[[nodiscard]] bool origin_allowed(std::string_view origin, std::string_view host, bool tls,
                                  const std::vector<std::string>& allowed_origins);

}  // namespace ambd::web
