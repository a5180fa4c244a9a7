#include "web/web_server.hpp"

#include <pthread.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <system_error>
#include <thread>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "daemon/config/json_reader.hpp"

namespace ambd::web {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;

std::chrono::milliseconds ms(double s) {
  return std::chrono::milliseconds(static_cast<std::int64_t>(s * 1000.0));
}

ApiResponse plain_error(int status, const std::string& why) {
  return ApiResponse{status,
                     "application/json",
                     nlohmann::ordered_json{{"error", why}}.dump(
                         -1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) +
                         "\n",
                     {}};
}

// One connection: read a request (limits, timeout), hand it to the Api, write its answer,
// then read the next. The Api answers through respond(), which may run on the main thread;
// it posts the answer to this connection's strand.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, const ServerLimits& limits, Api& api,
          std::atomic<std::size_t>& sessions)
      : stream_(std::move(socket)), limits_(limits), api_(api), sessions_(sessions) {
    beast::error_code ec;
    const auto peer = stream_.socket().remote_endpoint(ec);
    client_ = ec ? "unknown" : peer.address().to_string();
    ++sessions_;
  }
  ~Session() { --sessions_; }

  void start() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->read(); });
  }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(ServerLimits::kHeaderBytes);
    parser_->body_limit(ServerLimits::kBodyBytes);
    stream_.expires_after(ms(limits_.read_timeout_s));
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == net::error::operation_aborted || ec == net::error::connection_reset) {
      return close();
    }
    if (ec == http::error::body_limit) {
      const std::string why =
          "request body over " + std::to_string(ServerLimits::kBodyBytes) + " bytes";
      const auto& head = parser_->get();  // the header is whole: the length said too much
      api_.refused_by_transport(ApiRequest{std::string(head.method_string()),
                                           std::string(head.target()), "", "", client_},
                                413, why);
      return write(plain_error(413, why), true);
    }
    if (ec == http::error::header_limit) {
      return write(plain_error(431, "request header over " +
                                        std::to_string(ServerLimits::kHeaderBytes) + " bytes"),
                   true);
    }
    if (ec) return write(plain_error(400, "malformed HTTP request: " + ec.message()), true);
    stream_.expires_never();  // the Api answers within the command timeout
    const auto& req = parser_->get();
    keep_alive_ = req.keep_alive();
    ApiRequest request{std::string(req.method_string()), std::string(req.target()),
                       std::string(req[http::field::authorization]), req.body(), client_};
    api_.handle(request, [self = shared_from_this()](ApiResponse response) {
      net::post(self->stream_.get_executor(), [self, r = std::move(response)]() mutable {
        self->write(std::move(r), !self->keep_alive_);
      });
    });
  }

  // One outstanding write: a session reads its next request only after this completes.
  void write(ApiResponse r, bool close_after) {
    auto res = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(r.status), 11);
    res->set(http::field::server, "ambd");
    res->set(http::field::content_type, r.content_type);
    for (const auto& [name, value] : r.headers) res->set(name, value);
    res->body() = std::move(r.body);
    res->keep_alive(!close_after);
    res->prepare_payload();
    stream_.expires_after(ms(limits_.write_timeout_s));
    http::async_write(
        stream_, *res,
        [self = shared_from_this(), res, close_after](beast::error_code ec, std::size_t) {
          if (ec) return;
          if (close_after) return self->close();
          self->read();
        });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  const ServerLimits& limits_;
  Api& api_;
  std::atomic<std::size_t>& sessions_;
  std::string client_;
  bool keep_alive_ = true;
};

}  // namespace

bool is_loopback_address(const std::string& address) {
  beast::error_code ec;
  const auto a = net::ip::make_address(address, ec);
  if (ec) throw config::ConfigError("web.address: \"" + address + "\" is not an IP address");
  return a.is_loopback();
}

struct WebServer::Impl {
  Impl(const std::string& address, int port, ServerLimits l, Api& a)
      : limits(l), api(a), acceptor(io) {
    beast::error_code ec;
    const auto ip = net::ip::make_address(address, ec);
    if (ec) throw config::ConfigError("web.address: \"" + address + "\" is not an IP address");
    const tcp::endpoint endpoint(ip, static_cast<unsigned short>(port));
    // Asio's own exceptions are not std::system_error: check each step's code instead.
    auto check = [](const beast::error_code& e, const char* step) {
      if (e) throw std::system_error(e.value(), std::generic_category(), step);
    };
    acceptor.open(endpoint.protocol(), ec);
    check(ec, "socket");
    acceptor.set_option(net::socket_base::reuse_address(true), ec);
    check(ec, "SO_REUSEADDR");
    acceptor.bind(endpoint, ec);  // the port is taken, the address is not this host's
    check(ec, "bind");
    acceptor.listen(net::socket_base::max_listen_connections, ec);
    check(ec, "listen");
    api.set_sessions([this] { return sessions.load(); });
    api.set_defer([this](std::function<void()> work) { net::post(io, std::move(work)); });
  }

  void accept() {
    acceptor.async_accept(net::make_strand(io), [this](beast::error_code ec, tcp::socket s) {
      if (ec == net::error::operation_aborted) return;
      if (!ec) {
        std::make_shared<Session>(std::move(s), limits, api, sessions)->start();
        return accept();
      }
      // Out of file descriptors or the like: try again a little later, not in a busy loop.
      retry.expires_after(std::chrono::milliseconds(100));
      retry.async_wait([this](beast::error_code e) {
        if (!e) accept();
      });
    });
  }

  ServerLimits limits;
  Api& api;
  // Before io: the sessions its handlers still hold count down on destruction.
  std::atomic<std::size_t> sessions{0};
  net::io_context io{1};
  tcp::acceptor acceptor;
  net::steady_timer retry{io};
  std::thread thread;
};

WebServer::WebServer(const std::string& address, int port, ServerLimits limits, Api& api)
    : impl_(std::make_unique<Impl>(address, port, limits, api)) {}

WebServer::~WebServer() {
  stop();
}

int WebServer::port() const noexcept {
  beast::error_code ec;
  return impl_->acceptor.local_endpoint(ec).port();
}

void WebServer::start() {
  impl_->accept();
  impl_->thread = std::thread([this] {
    // A handler that throws must not end the daemon (std::terminate): log it, serve on.
    for (;;) {
      try {
        impl_->io.run();
        return;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "<3>ambd: web: request handler failed: %s\n", e.what());
      }
    }
  });
  (void)pthread_setname_np(impl_->thread.native_handle(), "ambd-web");
}

void WebServer::stop() {
  if (!impl_->thread.joinable()) return;
  impl_->io.stop();
  impl_->thread.join();
}

}  // namespace ambd::web
