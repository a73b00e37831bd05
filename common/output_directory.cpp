#include "common/output_directory.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <iterator>
#include <system_error>

#include "common/directory_lock.h"
#include "common/input_error.h"

namespace kart {
namespace fs = std::filesystem;

namespace {

/// The process id of a TARGET.tmp.PID (or TARGET.old.PID) name beside `target`, or 0.
pid_t temporaryOwner(const fs::path& entry, const fs::path& target) {
  const std::string name = entry.filename().string();
  const std::string base = target.filename().string();
  for (const char* kind : {".tmp.", ".old."}) {
    const std::string prefix = base + kind;
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) {
      return 0;
    }
    return static_cast<pid_t>(std::stol(digits));
  }
  return 0;
}

/// Whether process `pid` runs (a zombie, dead but not yet reaped, does not).
bool alive(pid_t pid) {
  if (::kill(pid, 0) != 0 && errno != EPERM) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');  // the state follows "pid (name)"
  return close == std::string::npos || close + 2 >= text.size() || text[close + 2] != 'Z';
}

/// Whether the existing directory `dir` may be replaced: empty, or written by a kart command
/// (its marker, or a run summary of a version from before the marker).
bool replaceable(const fs::path& dir) {
  std::error_code error;
  return fs::is_empty(dir, error) || fs::exists(dir / kOutputMarker, error) ||
         fs::exists(dir / "summary.json", error);
}

}  // namespace

void checkOutputDirectoryPath(const fs::path& path, const std::string& option) {
  if (path.empty()) throw InputError(option, 0, "", "an empty output path");
  std::error_code error;
  // The nearest part of the path that exists must be a directory (a file cannot hold one).
  for (fs::path part = fs::absolute(path, error); !part.empty(); part = part.parent_path()) {
    const fs::file_status status = fs::status(part, error);
    if (fs::exists(status)) {
      if (!fs::is_directory(status)) {
        throw InputError(option, 0, "",
                         part == fs::absolute(path)
                             ? path.string() + " is a file, not a directory"
                             : path.string() + " lies under the file " + part.string());
      }
      if (::access(part.c_str(), W_OK | X_OK) != 0) {
        throw InputError(option, 0, "", path.string() + ": cannot write in " + part.string());
      }
      break;
    }
    if (part == part.root_path()) break;
  }
  if (const auto campaign = DirectoryLock::heldAbove(path)) {
    throw InputError(
        option, 0, "",
        path.string() + " lies in " + campaign->string() + ", which a running kart campaign holds");
  }
}

void removeStaleTemporaries(const fs::path& target) {
  std::error_code error;
  const fs::path folder = fs::absolute(target, error).parent_path();
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    const pid_t owner = temporaryOwner(it->path(), fs::absolute(target));
    if (owner > 0 && owner != ::getpid() && !alive(owner)) {
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
}

OutputDirectory::OutputDirectory(const std::string& target, const std::string& option)
    : target_(target) {
  checkOutputDirectoryPath(target, option);
  std::error_code error;
  if (fs::is_directory(target, error) && !replaceable(target)) {
    throw InputError(option, 0, "",
                     target + " exists and holds no earlier kart run (no " + kOutputMarker +
                         " or summary.json): give a new directory");
  }
  const fs::path absolute = fs::absolute(target);
  fs::create_directories(absolute.parent_path(), error);
  if (error) {
    throw InputError(option, 0, "", target + ": cannot create its folder: " + error.message());
  }
  removeStaleTemporaries(absolute);
  path_ = target + ".tmp." + std::to_string(::getpid());
  fs::remove_all(path_, error);
  if (!fs::create_directory(path_, error)) {
    throw InputError(option, 0, "", target + ": cannot create " + path_ + ": " + error.message());
  }
  std::ofstream marker(fs::path(path_) / kOutputMarker);
  marker << "written by kart; replaced whole by the next run into this directory\n";
}

OutputDirectory::~OutputDirectory() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

void OutputDirectory::commit() {
  if (committed_) return;
  std::error_code error;
  // A previous run's directory goes aside first (rename cannot replace a non-empty one),
  // then away; killed in between, the next run removes the aside copy as stale.
  const std::string aside = target_ + ".old." + std::to_string(::getpid());
  const bool had_previous = fs::exists(target_, error);
  if (had_previous) {
    fs::rename(target_, aside, error);
    if (error) {
      throw InputError(target_, 0, "", "cannot move the previous run aside: " + error.message());
    }
  }
  fs::rename(path_, target_, error);
  if (error) {
    const std::string reason = "cannot put the run in place: " + error.message();
    if (had_previous) fs::rename(aside, target_, error);
    throw InputError(target_, 0, "", reason);
  }
  if (had_previous) fs::remove_all(aside, error);
  path_ = target_;
  committed_ = true;
}

}  // namespace kart
