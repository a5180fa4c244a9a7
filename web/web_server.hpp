#pragma once
// The web API's HTTP/1.1 and WebSocket server (Boost.Beast on Asio): one io_context on a
// thread of its own, never the RT thread. Per connection: header limit 8 KiB, body limit
// 16 KiB (413), a read timeout against slow clients (a half-sent request holds only its own
// connection), one request at a time and so one outstanding write. GET /api/v1/stream upgrades
// to a WebSocket (web/stream_session.hpp) after the Origin and read rules; the telemetry
// thread's frames reach every client through publish(). With a certificate and key, TLS only
// (every connection, HTTP and WebSocket alike). Boost stays in web_server.cpp.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "web/api.hpp"
#include "web/stream_frame.hpp"
#include "web/stream_session_limits.hpp"

namespace ambd::web {

struct ServerLimits {
  static constexpr std::size_t kHeaderBytes = 8 * 1024;
  static constexpr std::size_t kBodyBytes = 16 * 1024;
  double read_timeout_s = 10.0;   ///< a request's header and body must arrive within this
  double write_timeout_s = 10.0;  ///< and its answer leave within this
  StreamLimits stream{};
};

struct ServerSecurity {
  /// Origins (scheme://host[:port]) besides the server's own that may open the stream.
  std::vector<std::string> allowed_origins;
  /// PEM files; both set: TLS on every connection. Read (and checked) by the constructor.
  std::string tls_cert_file;
  std::string tls_key_file;
  [[nodiscard]] bool tls() const noexcept { return !tls_cert_file.empty(); }
};

/// Whether address is a loopback address (127.0.0.0/8, ::1); throws config::ConfigError if it
/// is not an IP address.
[[nodiscard]] bool is_loopback_address(const std::string& address);

class WebServer {
 public:
  /// Binds and listens on address:port (port 0: an ephemeral one). Throws std::system_error
  /// (port taken, no such address) or config::ConfigError (not an IP address; a certificate
  /// or key that cannot be read or do not match, naming the file).
  WebServer(const std::string& address, int port, ServerLimits limits, Api& api,
            ServerSecurity security = {});
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;
  /// stop().
  ~WebServer();

  /// The port bound (the ephemeral one for port 0).
  [[nodiscard]] int port() const noexcept;
  /// Starts the server's thread (it inherits the caller's signal mask and scheduling).
  void start();
  /// Stops accepting and serving, and joins the thread; open connections are dropped.
  void stop();

  /// Any thread: hands frame to every stream client (each keeps the newest of its kind).
  void publish(StreamFrame frame);
  /// Any thread: stream clients connected now.
  [[nodiscard]] std::size_t stream_clients() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ambd::web
