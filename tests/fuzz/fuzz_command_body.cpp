// Fuzz target: the body of POST /api/v1/commands (web::read_command_request over the shared
// JSON reader and the operator-script vocabulary). Any input either gives an operator command
// whose values are in the vocabulary's ranges, or throws config::ConfigError naming the
// request body; anything else (another exception, a crash, a sanitizer report) is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "control/controllers/compensation_control.hpp"
#include "daemon/config/json_reader.hpp"
#include "fuzz_rig.hpp"
#include "web/command_request.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto& cfg = ambd::fuzz::shipped_config();
  const auto* compensation =
      dynamic_cast<const ambd::control::CompensationControl*>(cfg.controller.get());
  const std::string_view body(reinterpret_cast<const char*>(data), size);
  try {
    const auto c = ambd::web::read_command_request(body, *cfg.plant, compensation);
    using ambd::supervisor::CommandType;
    if (c.type == CommandType::kSetSpeed && !(c.speed_hz >= 0.0 && c.speed_hz <= 5000.0)) {
      std::abort();
    }
    if (c.type == CommandType::kCalibrateRunout && !(c.duration_s > 0.0 && c.duration_s <= 600.0)) {
      std::abort();
    }
    if (c.id != 0 || !std::isfinite(c.speed_hz) || !std::isfinite(c.duration_s)) std::abort();
  } catch (const ambd::config::ConfigError& e) {
    if (std::string_view(e.what()).find("request body") == std::string_view::npos) std::abort();
  }
  return 0;
}
