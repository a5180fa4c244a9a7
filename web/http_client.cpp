#include "web/http_client.hpp"

#include <chrono>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

namespace ambd::web {

HttpAnswer http_request(const std::string& host, int port, const std::string& method,
                        const std::string& target, const std::string& body,
                        const std::string& token, double timeout_s) {
  namespace net = boost::asio;
  namespace beast = boost::beast;
  namespace http = beast::http;
  net::io_context io;
  beast::tcp_stream stream(io);
  beast::error_code ec;
  HttpAnswer a;
  const auto deadline = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000.0));
  const auto endpoints = net::ip::tcp::resolver(io).resolve(host, std::to_string(port), ec);
  if (ec) return {0, "", "cannot resolve " + host + ": " + ec.message()};
  stream.expires_after(deadline);
  stream.connect(endpoints, ec);
  if (ec)
    return {0, "", "cannot connect to " + host + ":" + std::to_string(port) + ": " + ec.message()};
  http::request<http::string_body> req(http::string_to_verb(method), target, 11);
  req.set(http::field::host, host);
  req.set(http::field::user_agent, "ambd-ctl");
  if (!token.empty()) req.set(http::field::authorization, "Bearer " + token);
  if (!body.empty()) {
    req.set(http::field::content_type, "application/json");
    req.body() = body;
  }
  req.prepare_payload();
  http::write(stream, req, ec);
  if (ec) return {0, "", "cannot send: " + ec.message()};
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res, ec);
  if (ec) return {0, "", "no answer: " + ec.message()};
  a.status = static_cast<int>(res.result_int());
  a.body = res.body();
  return a;
}

}  // namespace ambd::web
