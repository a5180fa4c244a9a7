#include "web/origin_check.hpp"

#include <algorithm>
#include <cctype>

namespace ambd::web {
namespace {

bool equal_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace

bool origin_allowed(std::string_view origin, std::string_view host, bool tls,
                    const std::vector<std::string>& allowed_origins) {
  if (origin.empty()) return true;
  for (const std::string& a : allowed_origins) {
    if (equal_ignoring_case(origin, a)) return true;
  }
  if (host.empty()) return false;
  const std::string own = std::string(tls ? "https://" : "http://") + std::string(host);
  return equal_ignoring_case(origin, own);
}

}  // namespace ambd::web
