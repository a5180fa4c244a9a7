// The CAN rig's configs through the binary: `ambd check-config` accepts the shipped UDP and
// SocketCAN configs; a control rate above the bus's 70 % refuses both check-config and run
// (exit 2) naming the rate that fits; a UDP rig that never answers stops run at configure
// (exit 2, naming the link) before anything is energised.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace {

namespace fs = std::filesystem;
using ambd::test::run_ambd;

std::string dirs(const fs::path& dir) {
  return " --state-dir " + (dir / "state").string() + " --log-dir " + (dir / "log").string();
}

// A shipped CAN config with its files absolute, changed by edit, written into dir.
template <typename Edit>
std::string changed_config(const fs::path& dir, const std::string& shipped, Edit edit) {
  nlohmann::json cfg = ambd::test::read_shipped_json(shipped);
  cfg["rig"]["description"] = ambd::test::repo_path("config/rigs/paper_a_can.json");
  cfg["controller"] = ambd::test::repo_path("config/controllers/pid_paper_a.json");
  cfg["supervisor"] = ambd::test::repo_path("config/supervisor/supervisor.json");
  cfg["web"]["enabled"] = false;
  edit(cfg);
  const fs::path path = dir / "config.json";
  ambd::test::write_json_file(path, cfg);
  return path.string();
}

TEST(CanRigConfigCli, CheckConfigAcceptsTheShippedCanConfigs) {
  for (const char* name : {"config/ambd_udp.json", "config/ambd_can.json"}) {
    const fs::path dir = ambd::test::fresh_scratch_dir("ambd_can_config", "shipped");
    const auto r = run_ambd("check-config " + ambd::test::repo_path(name) + dirs(dir));
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.output;
    EXPECT_NE(r.output.find("ok (2 axes, 4000 Hz)"), std::string::npos) << r.output;
  }
}

TEST(CanRigConfigCli, ARateAboveTheBusLimitIsRefusedNamingTheRateThatFits) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_can_config", "bus_limit");
  const std::string config = changed_config(
      dir, "config/ambd_udp.json", [](nlohmann::json& c) { c["control_rate_hz"] = 10000; });
  const auto check = run_ambd("check-config " + config + dirs(dir));
  const auto run = run_ambd("run --config " + config + " --duration-s 0.2" + dirs(dir));
  for (const auto& r : {check, run}) {
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("/control_rate_hz: 10000 Hz takes 163.3 % of the CAN FD bus"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("above the 70 % limit: at most 4245 Hz fits"), std::string::npos)
        << r.output;
  }
  // Classic CAN at 1 Mbit/s carries less: 1780 Hz for 2 axes (floor of 1781.x).
  const std::string classic = changed_config(dir, "config/ambd_udp.json", [](nlohmann::json& c) {
    c["rig"]["can"]["variant"] = "classic";
    c["rig"]["can"].erase("data_bps");
  });
  const auto r = run_ambd("check-config " + classic + dirs(dir));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("at most 1780 Hz fits"), std::string::npos) << r.output;
}

TEST(CanRigConfigCli, ACanConfigRefusesASimPlantAndTheOldRigString) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_can_config", "refusals");
  const std::string with_plant = changed_config(dir, "config/ambd_udp.json", [](nlohmann::json& c) {
    c["plant"] = {{"model", "A"}, {"params", ambd::test::repo_path("config/plants/paper_a.json")}};
  });
  auto r = run_ambd("check-config " + with_plant + dirs(dir));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/plant: a CAN rig has no sim plant"), std::string::npos) << r.output;
  const std::string old =
      changed_config(dir, "config/ambd_udp.json", [](nlohmann::json& c) { c["rig"] = "sim"; });
  r = run_ambd("check-config " + old + dirs(dir));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/rig: is now an object: {\"backend\": \"sim\"}"), std::string::npos)
      << r.output;
}

TEST(CanRigConfigCli, RunStopsAtConfigureWhenTheRigNeverAnswers) {
  const fs::path dir = ambd::test::fresh_scratch_dir("ambd_can_config", "no_rig");
  const std::string config = changed_config(dir, "config/ambd_udp.json", [](nlohmann::json& c) {
    c["rig"]["can"]["udp"]["local_port"] = 0;
    c["rig"]["can"]["udp"]["peer_port"] = 9;  // discard: nobody answers there
    c["rig"]["can"]["configure_timeout_s"] = 0.2;
  });
  const auto r = run_ambd("run --config " + config + " --duration-s 1" + dirs(dir));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("can rig: no valid status frame from the rig on udp:127.0.0.1:9 within "
                          "0.2 s"),
            std::string::npos)
      << r.output;
}

}  // namespace
