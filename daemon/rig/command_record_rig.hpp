#pragma once
// A rig around a rig that mirrors every command it passes on into a small file mapped in
// memory (MAP_SHARED): the file holds, at any moment, the last command the rig was given, and
// keeps it when the process dies however it dies (the kernel owns the page). So a crash can be
// checked from outside: were the coils commanded off before the process ended
// (`ambd run --rig-command-record FILE`, docs/daemon.md "Terminate guard")? One memcpy-sized
// store per write: real-time safe, and async-signal-safe (the terminate guard writes through
// it from a signal handler).
#include <cstdint>
#include <string>

#include "daemon/rig/forwarding_rig.hpp"

namespace ambd::daemon {

/// The file's layout (native byte order), rewritten in place on every command.
struct RigCommandRecord {
  static constexpr std::uint64_t kMagic = 0x31646d6362646d61ULL;  // "ambdcmd1" little-endian
  std::uint64_t magic = kMagic;
  std::uint64_t writes = 0;  ///< commands taken so far (stored last)
  std::uint32_t axes = 0;
  std::uint32_t coils_on = 0;
  double current_ref_A[control::kMaxAxes] = {};
  std::uint8_t axis_coils_on[control::kMaxAxes] = {};
};

class CommandRecordRig final : public ForwardingRig {
 public:
  /// Borrows inner. Creates or truncates path and maps it; throws std::system_error naming it.
  CommandRecordRig(Rig& inner, const std::string& path);
  CommandRecordRig(const CommandRecordRig&) = delete;
  CommandRecordRig& operator=(const CommandRecordRig&) = delete;
  ~CommandRecordRig() override;

  /// Records the command, then passes it on.
  RigStatus write(const RigCommand& command) noexcept override;

 private:
  RigCommandRecord* record_ = nullptr;  // the mapping
};

}  // namespace ambd::daemon
