// atomic_file: the replaced file is always the old or the new content, whole. The kill test
// execs this test binary as a child that rewrites one file in a loop and SIGKILLs it at random
// moments, many times, checking the file after each kill.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/records/atomic_file.hpp"

namespace {

namespace fs = std::filesystem;
using ambd::daemon::read_whole_file;
using ambd::daemon::write_file_atomically;

constexpr const char* kChildEnv = "AMBD_ATOMIC_REWRITE_FILE";
constexpr const char* kReadyFdEnv = "AMBD_ATOMIC_READY_FD";

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ambd_atomic_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d / name;
}

// Generation n: a header, a body whose length and byte depend on n, a trailer. Large enough
// (up to 256 KiB) that a kill often lands inside a write.
std::string content_of(std::uint64_t n) {
  const std::size_t len = 1000 + static_cast<std::size_t>((n * 7919) % 262144);
  return "gen=" + std::to_string(n) + " len=" + std::to_string(len) + "\n" +
         std::string(len, static_cast<char>('a' + n % 26)) + "\nend=" + std::to_string(n) + "\n";
}

// The generation whose exact content text is, or -1 if text is none (torn, mixed, empty).
long generation_of(const std::string& text) {
  unsigned long long n = 0;
  if (std::sscanf(text.c_str(), "gen=%llu", &n) != 1) return -1;
  return text == content_of(n) ? static_cast<long>(n) : -1;
}

TEST(AtomicFile, WritesAndReplacesLeavingNoTempFile) {
  const fs::path p = scratch("plain.txt");
  write_file_atomically(p, "first\n");
  std::string text;
  ASSERT_TRUE(read_whole_file(p, text));
  EXPECT_EQ(text, "first\n");
  write_file_atomically(p, "second, longer\n");
  ASSERT_TRUE(read_whole_file(p, text));
  EXPECT_EQ(text, "second, longer\n");
  write_file_atomically(p, "");
  ASSERT_TRUE(read_whole_file(p, text));
  EXPECT_EQ(text, "");
  for (const auto& entry : fs::directory_iterator(p.parent_path())) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST(AtomicFile, MissingFileReadsAsNothingAndMissingDirectoryThrows) {
  std::string text = "unchanged";
  EXPECT_FALSE(read_whole_file(scratch("absent.txt"), text));
  EXPECT_THROW(write_file_atomically(scratch("no_such_dir") / "x" / "f.txt", "x"),
               std::system_error);
}

// The child's body: runs only when the parent set kChildEnv (otherwise skipped).
TEST(AtomicFileKillChild, RewritesForever) {
  const char* file = std::getenv(kChildEnv);
  if (file == nullptr) GTEST_SKIP() << "the child of AtomicFile.KillNineLeavesOldOrNewContent";
  std::string text;
  const long start = read_whole_file(file, text) ? generation_of(text) : -1;
  // Tell the parent the loop starts now: its random delay runs from here, not from exec.
  if (const char* fd = std::getenv(kReadyFdEnv)) {
    const char byte = 'r';
    (void)!write(std::atoi(fd), &byte, 1);
  }
  for (std::uint64_t n = static_cast<std::uint64_t>(start + 1);; ++n) {
    write_file_atomically(file, content_of(n));
  }
}

TEST(AtomicFile, KillNineLeavesOldOrNewContent) {
  const fs::path p = scratch("killed.txt");
  write_file_atomically(p, content_of(0));
  // Prepared before fork: the child only execs.
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  std::string filter = "--gtest_filter=AtomicFileKillChild.RewritesForever";
  std::string env = std::string(kChildEnv) + "=" + p.string();
  std::vector<char*> argv{const_cast<char*>(exe.c_str()), filter.data(), nullptr};
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  std::string ready_env = std::string(kReadyFdEnv) + "=" + std::to_string(ready[1]);
  std::vector<char*> envp{env.data(), ready_env.data(), nullptr};

  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> delay_us(0, 20'000);
  constexpr int kKills = 40;
  long last = 0;
  int advanced = 0;
  int mid_write = 0;
  for (int k = 0; k < kKills; ++k) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      execve(exe.c_str(), argv.data(), envp.data());
      _exit(127);
    }
    char byte = 0;
    ASSERT_EQ(read(ready[0], &byte, 1), 1) << "the child did not start";
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the child exited by itself: status " << status;

    std::string text;
    ASSERT_TRUE(read_whole_file(p, text)) << "kill " << k << ": the file is gone";
    const long gen = generation_of(text);
    ASSERT_GE(gen, 0) << "kill " << k << ": torn content of " << text.size() << " bytes";
    // Old or new: never older than what a previous kill left.
    ASSERT_GE(gen, last) << "kill " << k;
    if (gen > last) ++advanced;
    // A temp file left behind: this kill landed inside a rewrite (between open and rename).
    for (const auto& entry : fs::directory_iterator(p.parent_path())) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("." + p.filename().string() + ".", 0) == 0) {
        ++mid_write;
        fs::remove(entry.path());
      }
    }
    last = gen;
  }
  close(ready[0]);
  close(ready[1]);
  // The kills really interrupted a writing child (not only children that had not started).
  EXPECT_GE(advanced, kKills / 4) << "generations reached " << last;
  EXPECT_GT(mid_write, 0) << "no kill landed inside a rewrite";
  std::printf("%d kills: %d after progress, %d inside a rewrite, %ld generations written\n", kKills,
              advanced, mid_write, last);
  RecordProperty("generations", static_cast<int>(last));
}

}  // namespace
