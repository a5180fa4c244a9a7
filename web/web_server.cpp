#include "web/web_server.hpp"

#include <pthread.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <system_error>
#include <thread>
#include <type_traits>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>

#include "daemon/config/json_reader.hpp"
#include "web/origin_check.hpp"
#include "web/stream_session.hpp"

namespace ambd::web {
namespace {

namespace net = boost::asio;
namespace ssl = net::ssl;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

constexpr std::string_view kStreamPath = "/api/v1/stream";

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

// The stream clients, on the io thread only: publish() posts there.
struct StreamFanout {
  std::vector<std::weak_ptr<StreamClient>> clients;
  std::atomic<std::size_t> count{0};

  void add(std::weak_ptr<StreamClient> c) {
    prune();
    clients.push_back(std::move(c));
    count = clients.size();
  }
  void publish(const StreamFrame& frame) {
    prune();
    for (const auto& weak : clients) {
      if (const auto c = weak.lock()) c->offer(frame);
    }
  }
  void prune() {
    std::erase_if(clients, [](const std::weak_ptr<StreamClient>& c) { return c.expired(); });
    count = clients.size();
  }
};

struct Shared {
  const ServerLimits& limits;
  const ServerSecurity& security;
  Api& api;
  std::atomic<std::size_t>& sessions;
  StreamFanout& fanout;
};

// One connection: (TLS handshake,) read a request (limits, timeout), hand it to the Api, write
// its answer, then read the next; or, for GET /api/v1/stream, hand the connection to a
// StreamSession. The Api answers through respond(), which may run on the main thread; it posts
// the answer to this connection's strand.
template <class Stream>
class Session : public std::enable_shared_from_this<Session<Stream>> {
  static constexpr bool kTls = std::is_same_v<Stream, TlsStream>;

 public:
  Session(Stream&& stream, Shared shared) : stream_(std::move(stream)), s_(shared) {
    beast::error_code ec;
    const auto peer = beast::get_lowest_layer(stream_).socket().remote_endpoint(ec);
    client_ = ec ? "unknown" : peer.address().to_string();
    ++s_.sessions;
  }
  ~Session() { --s_.sessions; }

  void start() {
    net::dispatch(stream_.get_executor(), [self = this->shared_from_this()] {
      if constexpr (kTls) {
        beast::get_lowest_layer(self->stream_).expires_after(ms(self->s_.limits.read_timeout_s));
        self->stream_.async_handshake(ssl::stream_base::server, [self](beast::error_code ec) {
          if (!ec) self->read();
        });
      } else {
        self->read();
      }
    });
  }

 private:
  auto& lowest() { return beast::get_lowest_layer(stream_); }

  void read() {
    parser_.emplace();
    parser_->header_limit(ServerLimits::kHeaderBytes);
    parser_->body_limit(ServerLimits::kBodyBytes);
    lowest().expires_after(ms(s_.limits.read_timeout_s));
    http::async_read(stream_, buffer_, *parser_,
                     [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                       self->on_read(ec);
                     });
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
      s_.api.refused_by_transport(ApiRequest{std::string(head.method_string()),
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
    lowest().expires_never();  // the Api answers within the command timeout
    const auto& req = parser_->get();
    keep_alive_ = req.keep_alive();
    ApiRequest request{std::string(req.method_string()), std::string(req.target()),
                       std::string(req[http::field::authorization]), req.body(), client_};
    const std::string_view target = request.target;
    if (target.substr(0, target.find('?')) == kStreamPath) return upgrade(request);
    s_.api.handle(request, [self = this->shared_from_this()](ApiResponse response) {
      net::post(self->stream_.get_executor(), [self, r = std::move(response)]() mutable {
        self->write(std::move(r), !self->keep_alive_);
      });
    });
  }

  // GET /api/v1/stream: the Origin rule (403), the read rule (401/429), then the WebSocket.
  void upgrade(const ApiRequest& request) {
    const auto& req = parser_->get();
    if (req.method() != http::verb::get) {
      ApiResponse r = plain_error(
          405, request.method + " not allowed on " + std::string(kStreamPath) + " (allowed: GET)");
      r.headers.emplace_back("Allow", "GET");
      return write(std::move(r), true);
    }
    if (!websocket::is_upgrade(req)) {
      ApiResponse r = plain_error(426, std::string(kStreamPath) +
                                           " is a WebSocket: send "
                                           "Upgrade: websocket");
      r.headers.emplace_back("Upgrade", "websocket");
      return write(std::move(r), true);
    }
    const std::string origin(req[http::field::origin]);
    const std::string host(req[http::field::host]);
    if (!origin_allowed(origin, host, kTls, s_.security.allowed_origins)) {
      return write(plain_error(403, "Origin " + origin +
                                        " may not open the stream (not this server's own, "
                                        "nor in web.allowed_origins)"),
                   true);
    }
    if (auto refusal = s_.api.refuse_read(request, true)) return write(std::move(*refusal), true);
    StreamFanout& fanout = s_.fanout;
    std::make_shared<StreamSession<Stream>>(
        std::move(stream_), s_.limits.stream,
        [&fanout](std::weak_ptr<StreamClient> c) { fanout.add(std::move(c)); })
        ->run(parser_->release());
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
    lowest().expires_after(ms(s_.limits.write_timeout_s));
    http::async_write(
        stream_, *res,
        [self = this->shared_from_this(), res, close_after](beast::error_code ec, std::size_t) {
          if (ec) return;
          if (close_after) return self->close();
          self->read();
        });
  }

  void close() {
    if constexpr (kTls) {
      lowest().expires_after(ms(s_.limits.write_timeout_s));
      stream_.async_shutdown([self = this->shared_from_this()](beast::error_code) {
        beast::error_code ec;
        self->lowest().socket().close(ec);
      });
    } else {
      beast::error_code ec;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    }
  }

  Stream stream_;
  Shared s_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::string client_;
  bool keep_alive_ = true;
};

// The certificate chain and key, checked now so a bad file stops the start with its name.
void load_tls(ssl::context& ctx, const ServerSecurity& sec) {
  ctx.set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                  ssl::context::no_sslv3 | ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1 |
                  ssl::context::single_dh_use);
  beast::error_code ec;
  ctx.use_certificate_chain_file(sec.tls_cert_file, ec);
  if (ec) {
    throw config::ConfigError("web.tls.cert_file: " + sec.tls_cert_file +
                              ": not a readable PEM certificate (" + ec.message() + ")");
  }
  ctx.use_private_key_file(sec.tls_key_file, ssl::context::pem, ec);
  if (ec) {
    throw config::ConfigError("web.tls.key_file: " + sec.tls_key_file +
                              ": not a readable PEM private key, or not the certificate's (" +
                              ec.message() + ")");
  }
}

}  // namespace

bool is_loopback_address(const std::string& address) {
  beast::error_code ec;
  const auto a = net::ip::make_address(address, ec);
  if (ec) throw config::ConfigError("web.address: \"" + address + "\" is not an IP address");
  return a.is_loopback();
}

struct WebServer::Impl {
  Impl(const std::string& address, int port, ServerLimits l, Api& a, ServerSecurity sec)
      : limits(l), security(std::move(sec)), api(a), acceptor(io) {
    if (security.tls()) {
      tls.emplace(ssl::context::tls_server);
      load_tls(*tls, security);
    }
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
    api.set_sessions([this] { return sessions.load() + fanout.count.load(); });
    api.set_stream_clients([this] { return fanout.count.load(); });
    api.set_defer([this](std::function<void()> work) { net::post(io, std::move(work)); });
  }

  void accept() {
    acceptor.async_accept(net::make_strand(io), [this](beast::error_code ec, tcp::socket s) {
      if (ec == net::error::operation_aborted) return;
      if (!ec) {
        const Shared shared{limits, security, api, sessions, fanout};
        if (tls) {
          std::make_shared<Session<TlsStream>>(TlsStream(std::move(s), *tls), shared)->start();
        } else {
          std::make_shared<Session<PlainStream>>(PlainStream(std::move(s)), shared)->start();
        }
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
  ServerSecurity security;
  Api& api;
  std::optional<ssl::context> tls;
  // Before io: the sessions its handlers still hold count down on destruction.
  std::atomic<std::size_t> sessions{0};
  StreamFanout fanout;
  net::io_context io{1};
  tcp::acceptor acceptor;
  net::steady_timer retry{io};
  std::thread thread;
};

WebServer::WebServer(const std::string& address, int port, ServerLimits limits, Api& api,
                     ServerSecurity security)
    : impl_(std::make_unique<Impl>(address, port, limits, api, std::move(security))) {}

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

void WebServer::publish(StreamFrame frame) {
  if (impl_->fanout.count.load() == 0) return;
  net::post(impl_->io, [this, f = std::move(frame)] { impl_->fanout.publish(f); });
}

std::size_t WebServer::stream_clients() const noexcept {
  return impl_->fanout.count.load();
}

}  // namespace ambd::web
