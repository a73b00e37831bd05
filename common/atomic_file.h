#pragma once
// Writing results so that nothing is lost: the content goes to a file that is not yet the
// target (unnamed, O_TMPFILE, where the file system allows; else TARGET.kart-tmp.PID beside
// it), which is renamed over the target only once it is complete. A killed process leaves
// either the old file or the new one, never half of one, and (where the file could stay
// unnamed) nothing else.

#include <functional>
#include <ostream>
#include <string>

namespace kart {

/// A file being written that becomes `target` only on commit(): an unnamed file in the
/// target's folder (the kernel frees it if the process dies), or a named temporary where the
/// file system has no unnamed files. Destroyed uncommitted, it leaves nothing.
class PendingFile {
 public:
  /// Opens the pending file for reading and writing. Throws InputError naming `target` if the
  /// folder cannot be written.
  explicit PendingFile(std::string target);
  ~PendingFile();
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

  /// The open descriptor (closed on exec: a child that writes it, such as ffmpeg, is given
  /// it by ChildOptions::inherit).
  int descriptor() const { return fd_; }
  /// A path by which a child process opens the same file: /proc/self/fd/N in the child for
  /// an unnamed file, else the temporary's name.
  std::string pathForChild() const;
  /// The target.
  const std::string& target() const { return target_; }

  /// Fills the file through a stream and flushes it. Throws InputError if the disk is full.
  void write(const std::function<void(std::ostream&)>& fill);

  /// Gives the complete file its target's name, replacing what was there. Throws InputError
  /// if it cannot (the target is then untouched).
  void commit();

 private:
  std::string target_;
  std::string named_;  ///< the named temporary, empty for an unnamed file
  int fd_ = -1;
  bool committed_ = false;
};

/// Writes `path` atomically: `write` fills a stream on a PendingFile, which is flushed and
/// committed. Throws InputError if the folder cannot be written or the disk is full (nothing
/// is left of the new content; the old file stays).
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Copies the file `from` to `to` atomically (as writeFileAtomically). Throws InputError
/// if `from` cannot be read.
void copyFileAtomically(const std::string& from, const std::string& to);

}  // namespace kart
