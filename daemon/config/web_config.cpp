#include "daemon/config/web_config.hpp"

#include <optional>

namespace ambd::daemon {

WebConfig read_web_config(config::ObjectReader& root) {
  WebConfig c;
  // Absent: the defaults, written out all the same (docs/config.md, `ambd config --effective`).
  auto section = std::make_optional(root.object_or_empty("web"));
  c.enabled = section->boolean("enabled", c.enabled);
  c.address = section->string("address", c.address);
  if (c.address.empty()) section->fail("address", "must not be empty");
  c.port = static_cast<int>(section->integer("port", c.port, 0, 65535));
  c.token_file = section->string("token_file", c.token_file);
  if (section->has("public_read")) c.public_read = section->boolean("public_read");
  c.allow_plain_http = section->boolean("allow_plain_http", c.allow_plain_http);
  c.read_timeout_s = section->number("read_timeout_s", c.read_timeout_s, {0.1, 600.0});
  c.command_timeout_s = section->number("command_timeout_s", c.command_timeout_s, {0.01, 60.0});
  c.ui_dir = section->string("ui_dir", c.ui_dir);
  if (!c.ui_dir.empty()) c.ui_dir = config::resolve_config_path(section->source(), c.ui_dir);
  if (section->has("allowed_origins")) {
    const nlohmann::json& list = section->raw("allowed_origins");
    if (!list.is_array()) section->fail("allowed_origins", "must be a list of origins");
    for (const auto& o : list) {
      const std::string text = o.is_string() ? o.get<std::string>() : "";
      if (text.rfind("http://", 0) != 0 && text.rfind("https://", 0) != 0) {
        section->fail("allowed_origins",
                      "each must be an origin like \"https://rig-pc:8080\", got " + o.dump());
      }
      c.allowed_origins.push_back(text);
    }
  }
  auto tls = std::make_optional(section->object_or_empty("tls"));
  c.tls_cert_file = tls->string("cert_file", "");
  c.tls_key_file = tls->string("key_file", "");
  if (c.tls_cert_file.empty() != c.tls_key_file.empty()) {
    tls->fail(c.tls_cert_file.empty() ? "cert_file" : "key_file",
              "cert_file and key_file go together (both, or neither: no TLS)");
  }
  if (!c.tls_cert_file.empty()) {
    c.tls_cert_file = config::resolve_config_path(tls->source(), c.tls_cert_file);
    c.tls_key_file = config::resolve_config_path(tls->source(), c.tls_key_file);
  }
  tls->finish();
  section->finish();
  return c;
}

}  // namespace ambd::daemon
