#pragma once
// An exclusive lock on a campaign directory (DIR/.lock), held while a campaign runs there
// or is submitted from it: a second one is refused.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "common/input_error.h"

namespace kart::experiments {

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
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace kart::experiments
