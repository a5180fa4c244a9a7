#pragma once
// A blocking HTTP/1.1 client for one request (Boost.Beast), for `ambd ctl`: the same API the
// server answers, from a shell on the rig PC.
#include <string>

namespace ambd::web {

struct HttpAnswer {
  int status = 0;  ///< 0: no answer (cannot connect, timed out); error says why
  std::string body;
  std::string error;
};

/// method target on host:port, with "Authorization: Bearer token" if token is not empty and
/// a JSON body if body is not empty; gives up after timeout_s.
[[nodiscard]] HttpAnswer http_request(const std::string& host, int port, const std::string& method,
                                      const std::string& target, const std::string& body,
                                      const std::string& token, double timeout_s);

}  // namespace ambd::web
