#pragma once
// A small WebSocket client for the tests and the stream benchmark (Boost.Beast's), plain or
// TLS, every call bounded by a timeout: connect() returns the handshake's HTTP status (101 on
// success, the refusal's 401/403/... otherwise); read() the next text message or nothing.
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>

namespace ambd::test {

struct WsOptions {
  std::string target = "/api/v1/stream";
  std::string origin;         ///< "" : no Origin header
  std::string authorization;  ///< "" : none
  std::string ca_file;        ///< non-empty: TLS, the server's certificate verified against it
  double timeout_s = 5.0;
};

class WsClient {
 public:
  /// The handshake's HTTP status: 101 when open; 0 when the connection failed or timed out.
  int connect(int port, const WsOptions& o) {
    namespace beast = boost::beast;
    namespace websocket = beast::websocket;
    timeout_ = std::chrono::milliseconds(static_cast<long>(o.timeout_s * 1000));
    boost::asio::ip::tcp::endpoint ep(boost::asio::ip::make_address("127.0.0.1"),
                                      static_cast<unsigned short>(port));
    auto decorate = [o](websocket::request_type& req) {
      if (!o.origin.empty()) req.set(beast::http::field::origin, o.origin);
      if (!o.authorization.empty()) req.set(beast::http::field::authorization, o.authorization);
    };
    const std::string host = "127.0.0.1:" + std::to_string(port);
    beast::error_code ec;
    if (!o.ca_file.empty()) {
      tls_ctx_ = std::make_unique<boost::asio::ssl::context>(boost::asio::ssl::context::tls_client);
      tls_ctx_->load_verify_file(o.ca_file, ec);
      if (ec) return 0;
      tls_ctx_->set_verify_mode(boost::asio::ssl::verify_peer);
      tls_ =
          std::make_unique<websocket::stream<beast::ssl_stream<beast::tcp_stream>>>(io_, *tls_ctx_);
      beast::get_lowest_layer(*tls_).expires_after(timeout_);
      beast::get_lowest_layer(*tls_).connect(ep, ec);
      if (ec) return 0;
      tls_->next_layer().handshake(boost::asio::ssl::stream_base::client, ec);
      if (ec) return 0;
      beast::get_lowest_layer(*tls_).expires_never();
      tls_->set_option(websocket::stream_base::decorator(decorate));
      return handshake(*tls_, host, o.target);
    }
    plain_ = std::make_unique<websocket::stream<beast::tcp_stream>>(io_);
    beast::get_lowest_layer(*plain_).expires_after(timeout_);
    beast::get_lowest_layer(*plain_).connect(ep, ec);
    if (ec) return 0;
    beast::get_lowest_layer(*plain_).expires_never();
    plain_->set_option(websocket::stream_base::decorator(decorate));
    return handshake(*plain_, host, o.target);
  }

  /// The next message, or nothing (closed, error, or no message within timeout_s).
  std::optional<std::string> read(double timeout_s = 5.0) {
    return plain_ ? read_on(*plain_, timeout_s) : read_on(*tls_, timeout_s);
  }
  /// Sends one text message; false on error.
  bool write(const std::string& text) {
    boost::beast::error_code ec;
    if (plain_) {
      plain_->write(boost::asio::buffer(text), ec);
    } else {
      tls_->write(boost::asio::buffer(text), ec);
    }
    return !ec;
  }
  /// Why the last read ended ("" if it did not fail): the error, and the close code if any.
  [[nodiscard]] const std::string& last_error() const { return last_error_; }
  [[nodiscard]] int close_code() const {
    return static_cast<int>(plain_ ? plain_->reason().code : tls_->reason().code);
  }
  /// The response body of a refused handshake.
  [[nodiscard]] const std::string& refusal_body() const { return refusal_body_; }

 private:
  template <class Ws>
  int handshake(Ws& ws, const std::string& host, const std::string& target) {
    namespace beast = boost::beast;
    beast::websocket::response_type res;
    beast::error_code ec;
    bool done = false;
    ws.async_handshake(res, host, target, [&](beast::error_code e) {
      ec = e;
      done = true;
    });
    io_.restart();
    io_.run_for(timeout_);
    if (!done) {  // the server never answered: close, let the handshake end, give up
      beast::get_lowest_layer(ws).close();
      io_.restart();
      io_.run();
      return 0;
    }
    refusal_body_ = res.body();
    if (ec && res.result_int() == 0) return 0;
    return static_cast<int>(res.result_int());
  }

  template <class Ws>
  std::optional<std::string> read_on(Ws& ws, double timeout_s) {
    namespace beast = boost::beast;
    beast::flat_buffer buf;
    beast::error_code ec;
    bool done = false;
    ws.async_read(buf, [&](beast::error_code e, std::size_t) {
      ec = e;
      done = true;
    });
    io_.restart();
    io_.run_for(std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)));
    if (!done) {
      beast::get_lowest_layer(ws).close();  // the read is cancelled; the client is spent
      io_.restart();
      io_.run();
      last_error_ = "timeout";
      return std::nullopt;
    }
    if (ec) {
      last_error_ = ec.message();
      return std::nullopt;
    }
    last_error_.clear();
    return beast::buffers_to_string(buf.data());
  }

  boost::asio::io_context io_;
  std::chrono::milliseconds timeout_{5000};
  std::unique_ptr<boost::asio::ssl::context> tls_ctx_;
  std::unique_ptr<boost::beast::websocket::stream<boost::beast::tcp_stream>> plain_;
  std::unique_ptr<
      boost::beast::websocket::stream<boost::beast::ssl_stream<boost::beast::tcp_stream>>>
      tls_;
  std::string last_error_;
  std::string refusal_body_;
};

}  // namespace ambd::test
