// A path inside a config resolves against the config's own folder, whatever the working
// directory, and nothing resolves against the source tree.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "daemon/config/daemon_config.hpp"
#include "daemon/config/json_reader.hpp"
#include "daemon/config/plant_params.hpp"
#include "tests/repo_path.hpp"

namespace ambd::daemon {
namespace {

namespace fs = std::filesystem;

TEST(ConfigPath, RelativeToTheFolderOfTheFileItIsWrittenIn) {
  const config::JsonSource in_etc = config::parse_json("{}", "/etc/ambd/ambd.json");
  EXPECT_EQ(resolve_config_path(in_etc, "plants/paper_a.json"), "/etc/ambd/plants/paper_a.json");
  EXPECT_EQ(resolve_config_path(in_etc, "../x.json"), "/etc/ambd/../x.json");
  const config::JsonSource relative = config::parse_json("{}", "config/scenarios/s.json");
  EXPECT_EQ(resolve_config_path(relative, "../plants/paper_a.json"),
            "config/scenarios/../plants/paper_a.json");
}

TEST(ConfigPath, AbsoluteAsWrittenAndTextFromMemoryAgainstTheWorkingDirectory) {
  const config::JsonSource in_etc = config::parse_json("{}", "/etc/ambd/ambd.json");
  EXPECT_EQ(resolve_config_path(in_etc, "/srv/rig/plant.json"), "/srv/rig/plant.json");
  const config::JsonSource memory = config::parse_json("{}", "inline.json");
  EXPECT_EQ(resolve_config_path(memory, "plants/paper_a.json"), "plants/paper_a.json");
}

// The shipped config copied elsewhere with the files it names: it loads from another working
// directory, and a copy missing one of them fails naming the path under its own folder (not
// finding the source tree's file instead).
TEST(ConfigPath, ACopiedConfigTreeLoadsFromAnyWorkingDirectory) {
  const fs::path root =
      fs::temp_directory_path() / ("ambd_config_path_" + std::to_string(getpid()));
  fs::remove_all(root);
  for (const char* f :
       {"ambd.json", "plants/paper_a.json", "controllers/pid_paper_a.json",
        "supervisor/supervisor.json", "supervisor/theta_schedule_paper_a_notch.json"}) {
    fs::create_directories((root / f).parent_path());
    fs::copy_file(ambd::test::repo_path(std::string("config/") + f), root / f);
  }
  const fs::path cwd = fs::current_path();
  fs::current_path(fs::temp_directory_path());
  EXPECT_EQ(load_daemon_config((root / "ambd.json").string()).plant->axes(), 2U);
  fs::remove(root / "plants/paper_a.json");
  try {
    (void)load_daemon_config((root / "ambd.json").string());
    ADD_FAILURE() << "loaded without its plant file";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find((root / "plants/paper_a.json").string()),
              std::string::npos)
        << e.what();
  }
  fs::current_path(cwd);
  fs::remove_all(root);
}

}  // namespace
}  // namespace ambd::daemon
