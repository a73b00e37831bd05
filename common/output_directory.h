#pragma once
// A run's output directory, written whole or not at all. The files go into a fresh
// temporary directory beside the target (TARGET.tmp.PID); commit() puts it in the target's
// place, so that a directory never mixes two runs and a killed run leaves the previous one
// intact. Temporary directories of processes that died (SIGKILL) are removed by the next run.

#include <filesystem>
#include <string>

namespace kart {

/// The file that marks a directory as a kart command's output, which a later run may replace.
inline constexpr const char* kOutputMarker = ".kart-output";

/// The output directory of one run of a command (`kart race --out DIR`).
class OutputDirectory {
 public:
  /// Checks, before any work, that `target` can be written: InputError naming `option` and
  /// the path if it is a file, lies under one, cannot be created, is a directory that holds
  /// something else than an earlier run (it would be replaced), or lies inside a directory
  /// a running campaign holds. Removes stale TARGET.tmp.PID directories of dead processes and
  /// creates this process's own, empty.
  explicit OutputDirectory(const std::string& target, const std::string& option = "--out");
  /// Removes the temporary directory unless commit() ran (an error, an interrupt).
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  /// Where the run writes: the temporary directory until commit(), the target after.
  const std::string& path() const { return path_; }
  /// The target directory.
  const std::string& target() const { return target_; }

  /// Replaces the target with what was written (a previous run's directory is removed).
  /// Throws InputError if the rename fails; the written directory is then kept at path().
  void commit();

 private:
  std::string target_;
  std::string path_;
  bool committed_ = false;
};

/// Throws InputError(option, ...) naming `path` unless a directory can be created there (no
/// file in its way, writable) and no running campaign holds it or a directory above it.
void checkOutputDirectoryPath(const std::filesystem::path& path, const std::string& option);

/// Removes the TARGET.tmp.PID entries beside `target` whose process is no longer alive.
void removeStaleTemporaries(const std::filesystem::path& target);

}  // namespace kart
