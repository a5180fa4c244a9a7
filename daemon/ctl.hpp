#pragma once
// `ambd ctl`: the web API from a shell on the rig PC (docs/web-api.md, "ambd ctl"), for
// operators over ssh and for scripts. Prints the answer's body; the exit code follows the
// HTTP answer.
#include <cstdint>
#include <string>
#include <vector>

namespace ambd::daemon {

struct CtlOptions {
  std::string host = "127.0.0.1";
  int port = 8080;
  /// The bearer token's file; empty: $STATE_DIRECTORY/web-token, else var/lib/web-token.
  std::string token_file;
  double timeout_s = 5.0;
  /// status | metrics | events [N] | captures [NAME] | capture S | levitate | land |
  /// set-speed HZ | compensation on|off | calibrate-runout S | reset | params get |
  /// params set KEY=VALUE... | params validate KEY=VALUE... (KEY: SECTION.KEY as GET
  /// /api/v1/params lists them)
  std::vector<std::string> words;
  /// events: the lines after this one (as `events N`).
  std::uint64_t since = 0;
  /// events: print each event as a JSON line and keep polling for new ones, until Ctrl-C
  /// (exit 0) or the daemon is gone (4).
  bool follow = false;
  /// events --follow: between polls that found nothing new.
  double poll_s = 0.5;
};

/// Exit codes: 0 2xx; 1 409 or 422 (the supervisor or the parameter validation refused); 2 bad
/// usage or another 4xx (400, 404,
/// 405, 413); 3 401 or 429 (the token); 4 no answer or 5xx.
int run_ctl(const CtlOptions& options);

}  // namespace ambd::daemon
