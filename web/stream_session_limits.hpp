#pragma once
// The limits of a GET /api/v1/stream client (web/stream_session.hpp), apart so that the
// server's header needs no Boost.
#include <cstddef>

namespace ambd::web {

struct StreamLimits {
  double handshake_timeout_s = 10.0;
  double idle_timeout_s = 30.0;          ///< no data from the client (pongs count) for this
  double write_timeout_s = 10.0;         ///< a frame must leave within this, else the client goes
  std::size_t max_message_bytes = 4096;  ///< from the client (it sends nothing we need)
};

}  // namespace ambd::web
