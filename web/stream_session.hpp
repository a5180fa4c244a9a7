#pragma once
// One GET /api/v1/stream client (docs/web-api.md, "Stream"): the WebSocket after the upgrade,
// over plain TCP or TLS (Stream is beast::tcp_stream or beast::ssl_stream of one). Included by
// web_server.cpp only (Boost stays in the server's translation unit). Everything runs on the
// server's one io thread.
//   - handshake and idle timeouts (Beast's; the idle one pings, so a live client that only
//     listens stays), a maximum message size (a bigger client message closes with 1009),
//   - one outstanding write, from a StreamQueue (the newest frame of each kind), and a write
//     deadline: a client that does not take a frame in time is dropped. A stalled client so
//     costs its few queued shared frames; it never delays another client.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "web/stream_queue.hpp"
#include "web/stream_session_limits.hpp"

namespace ambd::web {

/// What the server's fan-out calls on each client.
class StreamClient {
 public:
  virtual ~StreamClient() = default;
  virtual void offer(const StreamFrame& frame) = 0;
};

template <class Stream>
class StreamSession final : public StreamClient,
                            public std::enable_shared_from_this<StreamSession<Stream>> {
 public:
  using Request = boost::beast::http::request<boost::beast::http::string_body>;
  /// on_open: called once the handshake is done (the fan-out registers the client).
  StreamSession(Stream&& stream, const StreamLimits& limits,
                std::function<void(std::weak_ptr<StreamClient>)> on_open)
      : ws_(std::move(stream)),
        limits_(limits),
        on_open_(std::move(on_open)),
        write_deadline_(ws_.get_executor()) {}

  void run(Request request) {
    namespace websocket = boost::beast::websocket;
    boost::beast::get_lowest_layer(ws_).expires_never();  // the websocket has its own timers
    websocket::stream_base::timeout t{};
    t.handshake_timeout = ms(limits_.handshake_timeout_s);
    t.idle_timeout = ms(limits_.idle_timeout_s);
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(boost::beast::http::field::server, "ambd"); }));
    ws_.read_message_max(limits_.max_message_bytes);
    ws_.auto_fragment(false);
    ws_.text(true);
    ws_.async_accept(request, [self = this->shared_from_this()](boost::beast::error_code ec) {
      if (ec) return;
      self->open_ = true;
      self->on_open_(self);
      self->read();
    });
  }

  void offer(const StreamFrame& frame) override {
    if (!open_) return;
    queue_.offer(frame);
    if (!writing_) write_next();
  }

 private:
  static std::chrono::milliseconds ms(double s) {
    return std::chrono::milliseconds(static_cast<std::int64_t>(s * 1000.0));
  }

  // The client sends nothing we use; reading keeps the pings answered, sees its close and
  // enforces the message size.
  void read() {
    ws_.async_read(in_,
                   [self = this->shared_from_this()](boost::beast::error_code ec, std::size_t) {
                     if (ec) return self->drop();
                     self->in_.consume(self->in_.size());
                     self->read();
                   });
  }

  void write_next() {
    if (!open_) return;
    in_flight_ = queue_.next();
    if (!in_flight_) return;
    writing_ = true;
    write_deadline_.expires_after(ms(limits_.write_timeout_s));
    write_deadline_.async_wait([self = this->shared_from_this()](boost::beast::error_code ec) {
      if (!ec) self->drop();  // the client took nothing for that long: stalled
    });
    ws_.async_write(boost::asio::buffer(*in_flight_),
                    [self = this->shared_from_this()](boost::beast::error_code ec, std::size_t) {
                      self->write_deadline_.cancel();
                      self->writing_ = false;
                      self->in_flight_.reset();
                      if (ec) return self->drop();
                      self->write_next();
                    });
  }

  // Closes the socket: every pending operation ends with an error, the last handler releases
  // the session.
  void drop() {
    open_ = false;
    boost::beast::error_code ec;
    boost::beast::get_lowest_layer(ws_).socket().close(ec);
  }

  boost::beast::websocket::stream<Stream> ws_;
  StreamLimits limits_;
  std::function<void(std::weak_ptr<StreamClient>)> on_open_;
  boost::asio::steady_timer write_deadline_;
  boost::beast::flat_buffer in_;
  StreamQueue queue_;
  std::shared_ptr<const std::string> in_flight_;
  bool writing_ = false;
  bool open_ = false;
};

}  // namespace ambd::web
