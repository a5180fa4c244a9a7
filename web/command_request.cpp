#include "web/command_request.hpp"

#include "daemon/config/json_reader.hpp"
#include "daemon/config/operator_script.hpp"
#include "daemon/config/timed_command.hpp"

namespace ambd::web {

supervisor::OperatorCommand read_command_request(std::string_view body, const plant::Plant& plant,
                                                 const control::CompensationControl* compensation) {
  config::JsonSource src = config::parse_json(body, "request body");
  if (!src.root.is_object()) throw config::ConfigError("request body: must be a JSON object");
  if (src.root.contains("t_s")) {
    throw config::ConfigError(src.where("/t_s") + "/t_s: unknown key (a command runs now)");
  }
  src.root["t_s"] = 0.0;  // now: the script reader's time of a command
  const config::TimedCommand c =
      config::read_command(config::ObjectReader(src, src.root, ""), plant, 0.0, compensation, true);
  const auto command = daemon::operator_command(c, 0);
  if (!command) throw config::ConfigError("request body: /command: not an operator command");
  return *command;
}

}  // namespace ambd::web
