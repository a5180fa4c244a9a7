#pragma once
// Replacing a file so that a crash (kill -9, power loss after the data reached the disk) at any
// moment leaves either the old content or the new one, never a mix or a truncated file:
//   write <dir>/.<name>.<pid>.<n>.tmp, fsync it, rename it over <name>, fsync <dir>.
// rename(2) within one directory is atomic; the first fsync makes sure the new name never
// points at data not yet on disk, the second that the rename itself is. Not real-time safe
// (blocking I/O): for the daemon's non-RT threads only.
#include <filesystem>
#include <string>
#include <string_view>

namespace ambd::daemon {

/// Writes content to path atomically (see above). Concurrent writers of one path each leave
/// a whole file (the last rename wins). A crash between open and rename can leave the temp
/// file behind: harmless, and never read. Throws std::system_error naming the path and the
/// failed call.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// fsync(2) of a directory, so that names created or renamed in it are on disk. Throws
/// std::system_error.
void fsync_directory(const std::filesystem::path& dir);

/// The whole content of a file; nothing if it does not exist. Throws std::system_error on any
/// other error.
[[nodiscard]] bool read_whole_file(const std::filesystem::path& path, std::string& content);

}  // namespace ambd::daemon
