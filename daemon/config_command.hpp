#pragma once
// `ambd config`: the daemon config with every default filled in (--effective FILE), and the
// schema of the config and scenario files as the readers apply it (--schema, docs/config.md).
#include <string>

namespace ambd::daemon {

/// The config at path as it loads, every default filled in, the controller and supervisor
/// sections inline: valid JSON that `ambd check-config` accepts and that loads to the same
/// config. Throws config::ConfigError as load_daemon_config does.
[[nodiscard]] std::string effective_config_text(const std::string& path);

/// docs/config.md: loads every shipped daemon config, scenario and operator script under
/// source_dir/config with the readers recording the keys they ask for, and writes them as
/// one Markdown table per section (type, default, allowed values).
[[nodiscard]] std::string schema_markdown(const std::string& config_dir);

}  // namespace ambd::daemon
