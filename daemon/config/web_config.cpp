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
  section->finish();
  return c;
}

}  // namespace ambd::daemon
