#pragma once
// An exclusive lock on a campaign directory (DIR/.lock), held while a campaign runs there
// or is submitted from it: a second campaign is refused, and so is any other command writing
// inside it (common/output_directory.h) but the campaign's own runs.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "common/input_error.h"

namespace kart {

/// An exclusive lock on DIR/.lock for the campaign's lifetime (released by the kernel when
/// the process dies, however it dies).
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::string& out_dir) {
    const std::string path = (std::filesystem::path(out_dir) / ".lock").string();
    fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(out_dir, 0, "", "cannot create " + path);
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      close(fd_);
      throw InputError(out_dir, 0, "", "another kart campaign is running in this directory");
    }
    // The campaign's own runs (child processes) inherit this and may write inside.
    setenv(kOwnerVariable, std::filesystem::weakly_canonical(out_dir).c_str(), 1);
  }
  ~DirectoryLock() { close(fd_); }

  /// Whether a campaign holds the lock of `out_dir` now.
  static bool held(const std::string& out_dir) {
    const std::string path = (std::filesystem::path(out_dir) / ".lock").string();
    const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool busy = flock(fd, LOCK_SH | LOCK_NB) != 0;
    close(fd);
    return busy;
  }
  /// The campaign directory, if any, that holds a lock over `path` (`path` itself or a
  /// directory above it) for another process than this one or its campaign's runs: where
  /// nothing else may write while the campaign runs.
  static std::optional<std::filesystem::path> heldAbove(const std::filesystem::path& path) {
    std::error_code error;
    const std::filesystem::path full = std::filesystem::weakly_canonical(path, error);
    if (error) return std::nullopt;
    const char* owner = std::getenv(kOwnerVariable);
    for (std::filesystem::path dir = full; !dir.empty(); dir = dir.parent_path()) {
      if ((owner == nullptr || dir != owner) && held(dir.string())) return dir;
      if (dir == dir.root_path()) break;
    }
    return std::nullopt;
  }

  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

  /// Set by a campaign for its runs: the directory it holds (absolute, canonical).
  static constexpr const char* kOwnerVariable = "KART_CAMPAIGN_DIRECTORY";

 private:
  int fd_ = -1;
};

}  // namespace kart
