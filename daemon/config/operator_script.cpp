#include "daemon/config/operator_script.hpp"

#include <algorithm>

#include "daemon/config/json_reader.hpp"

namespace ambd::daemon {

std::optional<supervisor::OperatorCommand> operator_command(const config::TimedCommand& c,
                                                            std::uint32_t id) {
  using config::CommandKind;
  using supervisor::OperatorCommand;
  switch (c.kind) {
    case CommandKind::kLevitate:
      return OperatorCommand::levitate(id);
    case CommandKind::kLand:
      return OperatorCommand::land(id);
    case CommandKind::kEnableCompensation:
      return OperatorCommand::enable_compensation({}, id);
    case CommandKind::kDisableCompensation:
      return OperatorCommand::disable_compensation(id);
    case CommandKind::kSetSpeed:
      return OperatorCommand::set_speed(c.speed_hz, id);
    case CommandKind::kReset:
      return OperatorCommand::reset(id);
    case CommandKind::kCalibrateRunout:
      return OperatorCommand::calibrate_runout(c.duration_s, id);
    case CommandKind::kReference:
    case CommandKind::kReferenceSine:
    case CommandKind::kSetNotchTheta:
    case CommandKind::kIdentifyStiffness:
    case CommandKind::kSetParams:           // the main thread's (LiveParamService), not the loop's
    case CommandKind::kMeasureSensitivity:  // a plan to the loop's excitation box
      return std::nullopt;
  }
  return std::nullopt;
}

std::vector<config::TimedCommand> load_operator_script(
    const std::string& path, const plant::Plant& plant,
    const control::CompensationControl* compensation) {
  const config::JsonSource src = config::load_json_file(path);
  config::ObjectReader root(src, src.root, "");
  root.schema_section("operator script");
  (void)root.string("description", "");
  auto list = root.array("commands");
  std::vector<config::TimedCommand> commands;
  constexpr double kLongestScript_s = 7.0 * 24.0 * 3600.0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    config::ObjectReader entry = list.object(i);
    // Supervised form: read_command refuses everything that is not an operator command.
    commands.push_back(config::read_command(entry, plant, kLongestScript_s, compensation, true));
    if (commands.back().kind == config::CommandKind::kMeasureSensitivity) {
      list.fail(i,
                "measure_sensitivity runs in `ambd simulate` only for now (ambd run has no "
                "excitation plan channel yet, docs/commissioning.md)");
    }
  }
  root.finish();
  std::stable_sort(
      commands.begin(), commands.end(),
      [](const config::TimedCommand& a, const config::TimedCommand& b) { return a.t_s < b.t_s; });
  return commands;
}

}  // namespace ambd::daemon
