#include "web/api_response.hpp"

namespace ambd::web {

std::string dump(const nlohmann::ordered_json& j) {
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

ApiResponse json_response(int status, const nlohmann::ordered_json& body) {
  return ApiResponse{status, "application/json", dump(body) + "\n", {}};
}

ApiResponse error(int status, const std::string& why) {
  return json_response(status, {{"error", why}});
}

std::optional<std::string_view> query_value(std::string_view query, std::string_view key) {
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const std::size_t eq = pair.find('=');
    if (pair.substr(0, eq) == key) {
      return eq == std::string_view::npos ? std::string_view{} : pair.substr(eq + 1);
    }
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return std::nullopt;
}

}  // namespace ambd::web
