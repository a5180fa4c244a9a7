#pragma once
// The API's answers, one way for every route file: a JSON body, an {"error": why} body, and the
// dump that never throws on bytes a client sent (a path, a key) that are not UTF-8.
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "web/api.hpp"

namespace ambd::web {

/// j as compact JSON; invalid UTF-8 is replaced, never thrown on.
[[nodiscard]] std::string dump(const nlohmann::ordered_json& j);
[[nodiscard]] ApiResponse json_response(int status, const nlohmann::ordered_json& body);
/// {"error": why} with status.
[[nodiscard]] ApiResponse error(int status, const std::string& why);

/// The value of key in a query "a=1&b=2" (as sent, not percent-decoded); nothing if absent.
[[nodiscard]] std::optional<std::string_view> query_value(std::string_view query,
                                                          std::string_view key);

}  // namespace ambd::web
