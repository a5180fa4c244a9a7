#pragma once
// The daemon config's "web" section: the operator's HTTP API (web/, docs/web-api.md).
#include <optional>
#include <string>
#include <vector>

#include "daemon/config/json_reader.hpp"

namespace ambd::daemon {

struct WebConfig {
  bool enabled = true;
  std::string address = "127.0.0.1";  ///< an IPv4 or IPv6 address to listen on
  int port = 8080;                    ///< 0: an ephemeral port (the daemon logs the one bound)
  /// The bearer token writes need (mode 0600; generated at first start). Empty:
  /// <state_dir>/web-token.
  std::string token_file;
  /// Reads without a token; unset: true on a loopback address, false otherwise.
  std::optional<bool> public_read;
  /// Listen on a non-loopback address without TLS (the daemon warns); off: such a config
  /// does not start.
  bool allow_plain_http = false;
  double read_timeout_s = 10.0;    ///< a request's header and body must arrive within this
  double command_timeout_s = 2.0;  ///< a command with no reply from the loop by then: 504
  /// The dashboard's built assets (resolved against the config's folder). Empty: found from
  /// the binary (web::default_ui_dir: the build's web/ui/dist, or /usr/share/ambd/ui).
  std::string ui_dir;
  /// Origins (scheme://host[:port]) besides the server's own whose pages may open the stream.
  std::vector<std::string> allowed_origins;
  /// "tls": {"cert_file", "key_file"} (PEM; both or neither): TLS on every connection.
  std::string tls_cert_file;
  std::string tls_key_file;
};

/// The optional "web" section (unknown keys are errors).
[[nodiscard]] WebConfig read_web_config(config::ObjectReader& root);

}  // namespace ambd::daemon
