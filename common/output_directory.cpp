#include "common/output_directory.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <system_error>
#include <vector>

#include "common/atomic_file.h"
#include "common/directory_lock.h"
#include "common/input_error.h"

namespace kart {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kMarkerFormat = "kart-output/1 ";
constexpr std::string_view kTemporaryInfix = ".kart-tmp.";
constexpr std::string_view kAsideInfix = ".kart-old.";

/// A sibling of `target` named TARGET + infix + PID.
fs::path sibling(const fs::path& target, std::string_view infix, pid_t pid) {
  return target.parent_path() /
         (target.filename().string() + std::string(infix) + std::to_string(static_cast<long>(pid)));
}

/// The process id in `name` if it is TARGET + infix + PID (digits only), or 0.
pid_t siblingOwner(const std::string& name, const std::string& base, std::string_view infix) {
  const std::string prefix = base + std::string(infix);
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return 0;
  const std::string digits = name.substr(prefix.size());
  if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return 0;
  return static_cast<pid_t>(std::stol(digits));
}

/// Whether process `pid` runs (a zombie, dead but not yet reaped, does not).
bool alive(pid_t pid) {
  if (::kill(pid, 0) != 0 && errno != EPERM) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');  // the state follows "pid (name)"
  return close == std::string::npos || close + 2 >= text.size() || text[close + 2] != 'Z';
}

/// A marked sibling of a dead process (TARGET.kart-tmp.PID or TARGET.kart-old.PID).
struct Leftover {
  fs::path path;
  bool aside = false;  ///< a previous output moved aside, not a temporary
};

std::vector<Leftover> leftoversBeside(const fs::path& target) {
  std::vector<Leftover> found;
  std::error_code error;
  const std::string base = target.filename().string();
  for (fs::directory_iterator it(target.parent_path(), error), end; !error && it != end;
       it.increment(error)) {
    const std::string name = it->path().filename().string();
    for (const bool aside : {false, true}) {
      const pid_t owner = siblingOwner(name, base, aside ? kAsideInfix : kTemporaryInfix);
      if (owner <= 0 || owner == ::getpid() || alive(owner)) continue;
      if (!it->is_directory(error) || !outputKindOf(it->path())) continue;  // not ours
      found.push_back({it->path(), aside});
    }
  }
  return found;
}

/// The kart output (a directory with a marker) that `dir` lies in, nearest first, if any.
std::optional<fs::path> enclosingOutput(const fs::path& dir) {
  for (fs::path part = dir.parent_path(); !part.empty(); part = part.parent_path()) {
    std::error_code error;
    if (fs::exists(part / kOutputMarker, error)) return part;
    if (part == part.root_path()) break;
  }
  return std::nullopt;
}

/// The directory whose campaign run this process is (set by the campaign), or empty.
fs::path campaignOfThisRun() {
  const char* owner = std::getenv(DirectoryLock::kOwnerVariable);
  return owner == nullptr ? fs::path() : fs::path(owner);
}

/// `path` made absolute and normal, through links where the path exists.
fs::path normalised(const fs::path& path) {
  std::error_code error;
  fs::path full = fs::weakly_canonical(fs::absolute(path, error), error);
  if (error) full = fs::absolute(path).lexically_normal();
  if (full.has_filename()) return full;
  return full.parent_path();  // "dir/" -> "dir"
}

/// Throws unless nothing stands in the way of creating `target` (a file, an unwritable folder).
void checkPathCanHoldADirectory(const fs::path& target, const std::string& shown,
                                const std::string& option) {
  std::error_code error;
  for (fs::path part = target; !part.empty(); part = part.parent_path()) {
    const fs::file_status status = fs::status(part, error);
    if (fs::exists(status)) {
      if (!fs::is_directory(status)) {
        throw InputError(option, 0, "",
                         part == target ? shown + " is a file, not a directory"
                                        : shown + " lies under the file " + part.string());
      }
      if (::access(part.c_str(), W_OK | X_OK) != 0) {
        throw InputError(option, 0, "", shown + ": cannot write in " + part.string());
      }
      return;
    }
    if (part == part.root_path()) return;
  }
}

/// Renames `from` to `to`, which must not exist (RENAME_NOREPLACE where the file system has it).
int renameNoReplace(const fs::path& from, const fs::path& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return errno;
  std::error_code error;
  if (fs::exists(to, error)) return EEXIST;
  return ::rename(from.c_str(), to.c_str()) == 0 ? 0 : errno;
}

}  // namespace

std::optional<OutputKind> outputKindOf(const fs::path& dir) {
  std::ifstream in(dir / kOutputMarker);
  std::string line;
  if (!in || !std::getline(in, line) || line.rfind(kMarkerFormat, 0) != 0) return std::nullopt;
  return parseEnum<OutputKind>(std::string_view(line).substr(kMarkerFormat.size()));
}

void writeOutputMarker(const fs::path& dir, OutputKind kind) {
  writeFileAtomically((dir / kOutputMarker).string(), [kind](std::ostream& out) {
    out << kMarkerFormat << enumName(kind)
        << "\nThis directory is a kart output: kart may replace or remove it whole.\n";
  });
}

void checkOutputDirectory(const fs::path& target, OutputKind kind, const OutputClaim& claim) {
  const std::string shown = target.string();
  if (target.empty()) throw InputError(claim.option, 0, "", "an empty output path");
  const fs::path full = normalised(target);
  checkPathCanHoldADirectory(full, shown, claim.option);
  if (const auto campaign = DirectoryLock::heldAbove(full)) {
    throw InputError(
        claim.option, 0, "",
        shown + " lies in " + campaign->string() + ", which a running kart campaign holds");
  }
  std::error_code error;
  if (fs::is_directory(full, error) && !fs::is_empty(full, error)) {
    const std::optional<OutputKind> found = outputKindOf(full);
    if (!found) {
      throw InputError(claim.option, 0, "",
                       shown + " holds files that no kart " + std::string(enumName(kind)) +
                           " wrote (it has no " + kOutputMarker +
                           "): give a new or empty directory");
    }
    if (*found != kind) {
      throw InputError(claim.option, 0, "",
                       shown + " is the output of a kart " + std::string(enumName(*found)) +
                           ", not of a kart " + std::string(enumName(kind)) +
                           ": give a new or empty directory");
    }
  }
  if (const std::optional<fs::path> outer = enclosingOutput(full)) {
    const bool allowed = (!claim.parent.empty() && *outer == normalised(claim.parent)) ||
                         *outer == campaignOfThisRun();
    if (!allowed) {
      const std::optional<OutputKind> outer_kind = outputKindOf(*outer);
      throw InputError(claim.option, 0, "",
                       shown + " lies inside " + outer->string() + ", the output of a kart " +
                           std::string(outer_kind ? enumName(*outer_kind) : "command") +
                           ", which its next run replaces: write outside it");
    }
  }
}

void checkOutputFile(const fs::path& target, const std::string& option) {
  const std::string shown = target.string();
  if (target.empty()) throw InputError(option, 0, "", "an empty output path");
  const fs::path full = normalised(target);
  std::error_code error;
  if (fs::is_directory(full, error)) {
    throw InputError(option, 0, "", shown + " is a directory, not a file");
  }
  checkPathCanHoldADirectory(full.parent_path(), full.parent_path().string(), option);
  if (const std::optional<fs::path> outer = enclosingOutput(full)) {
    if (*outer != campaignOfThisRun()) {
      const std::optional<OutputKind> outer_kind = outputKindOf(*outer);
      throw InputError(option, 0, "",
                       shown + " lies inside " + outer->string() + ", the output of a kart " +
                           std::string(outer_kind ? enumName(*outer_kind) : "command") +
                           ", which its next run replaces: write outside it");
    }
  }
  if (const auto campaign = DirectoryLock::heldAbove(full.parent_path())) {
    throw InputError(
        option, 0, "",
        shown + " lies in " + campaign->string() + ", which a running kart campaign holds");
  }
}

void removeOutputTree(const fs::path& dir) {
  std::error_code error;
  for (fs::directory_iterator it(dir, error), end; !error && it != end; it.increment(error)) {
    if (it->path().filename() == kOutputMarker) continue;
    std::error_code ignored;
    fs::remove_all(it->path(), ignored);
  }
  std::error_code ignored;
  fs::remove_all(dir, ignored);
}

void recoverOutput(const fs::path& given) {
  const fs::path target = normalised(given);
  std::error_code error;
  for (const Leftover& leftover : leftoversBeside(target)) {
    if (leftover.aside && !fs::exists(target, error)) {
      // Killed between moving the previous output aside and putting the new one in place.
      if (renameNoReplace(leftover.path, target) == 0) continue;
    }
    removeOutputTree(leftover.path);
  }
}

OutputDirectory::OutputDirectory(const std::string& target, OutputKind kind, OutputClaim claim)
    : target_(target) {
  if (target.empty()) throw InputError(claim.option, 0, "", "an empty output path");
  recoverOutput(target);
  checkOutputDirectory(target, kind, claim);
  const fs::path full = normalised(target);
  std::error_code error;
  fs::create_directories(full.parent_path(), error);
  if (error) {
    throw InputError(claim.option, 0, "",
                     target + ": cannot create its folder: " + error.message());
  }
  const fs::path temporary = sibling(full, kTemporaryInfix, ::getpid());
  if (fs::exists(temporary, error)) removeOutputTree(temporary);
  if (!fs::create_directory(temporary, error)) {
    throw InputError(claim.option, 0, "",
                     target + ": cannot create " + temporary.string() + ": " + error.message());
  }
  path_ = temporary.string();
  writeOutputMarker(temporary, kind);
}

OutputDirectory::~OutputDirectory() {
  if (!committed_ && !path_.empty()) removeOutputTree(path_);
}

void OutputDirectory::commit() {
  if (committed_) return;
  const fs::path target = normalised(target_);
  const fs::path written(path_);
  std::error_code error;
  if (!fs::exists(target, error)) {
    if (const int code = renameNoReplace(written, target); code != 0) {
      throw InputError(target_, 0, "",
                       std::string("cannot put the output in place: ") + std::strerror(code));
    }
  } else if (::renameat2(AT_FDCWD, written.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) ==
             0) {
    removeOutputTree(written);  // the previous output, now at the temporary's marked name
  } else if (errno == EINVAL || errno == ENOSYS) {
    // No exchange here: the previous output goes aside (marked, put back by the next run if
    // this one dies before the second rename), the new one in its place.
    const fs::path aside = sibling(target, kAsideInfix, ::getpid());
    if (::rename(target.c_str(), aside.c_str()) != 0) {
      throw InputError(
          target_, 0, "",
          std::string("cannot move the previous output aside: ") + std::strerror(errno));
    }
    if (::rename(written.c_str(), target.c_str()) != 0) {
      const std::string reason = std::strerror(errno);
      ::rename(aside.c_str(), target.c_str());
      throw InputError(target_, 0, "", "cannot put the output in place: " + reason);
    }
    removeOutputTree(aside);
  } else {
    throw InputError(target_, 0, "",
                     std::string("cannot put the output in place: ") + std::strerror(errno));
  }
  path_ = target_;
  committed_ = true;
}

void OutputDirectory::commitStep(const std::string& key) {
  // The key, then every file of the step with its size: a step missing one is not complete.
  const fs::path root(path_);
  writeFileAtomically((root / kStepKeyFile).string(), [&](std::ostream& out) {
    out << key << '\n';
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(root)) {
      const fs::path name = fs::relative(entry.path(), root);
      if (!entry.is_regular_file() || name == kStepKeyFile || name == kOutputMarker) continue;
      out << entry.file_size() << ' ' << name.string() << '\n';
    }
  });
  commit();
}

bool stepComplete(const fs::path& dir, OutputKind kind, const std::string& key) {
  if (outputKindOf(dir) != kind) return false;
  std::ifstream in(dir / kStepKeyFile);
  std::string recorded;
  if (!std::getline(in, recorded) || recorded != key) return false;
  std::uintmax_t size = 0;
  std::string name;
  while (in >> size && in.get() == ' ' && std::getline(in, name)) {
    std::error_code error;
    if (fs::file_size(dir / name, error) != size || error) return false;
  }
  return in.eof();
}

namespace {

constexpr const char* kResultFolder = "result";

/// Makes `link` a symbolic link to `to` in one rename (it may exist as another link).
void replaceWithLink(const fs::path& link, const fs::path& to) {
  const fs::path temporary = sibling(link, kTemporaryInfix, ::getpid());
  std::error_code error;
  fs::remove(temporary, error);
  fs::create_symlink(to, temporary, error);
  if (error) throw InputError(link.string(), 0, "", "cannot link: " + error.message());
  if (::rename(temporary.c_str(), link.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    fs::remove(temporary, error);
    throw InputError(link.string(), 0, "", "cannot link: " + reason);
  }
}

}  // namespace

ResultSet::ResultSet(const fs::path& dir, OutputKind kind)
    : dir_(dir), set_((dir / kResultFolder).string(), kind, OutputClaim{"--out", dir}) {}

void ResultSet::commit() {
  set_.commit();
  std::error_code error;
  const fs::path folder = dir_ / kResultFolder;
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    const fs::path name = it->path().filename();
    if (name == kOutputMarker) continue;
    const fs::path to = fs::path(kResultFolder) / name;
    const fs::path link = dir_ / name;
    std::error_code ignored;
    if (fs::is_symlink(link, ignored) && fs::read_symlink(link, ignored) == to) continue;
    replaceWithLink(link, to);
  }
  for (fs::directory_iterator it(dir_, error), end; !error && it != end; it.increment(error)) {
    std::error_code ignored;
    if (!it->is_symlink(ignored)) continue;
    const fs::path to = fs::read_symlink(it->path(), ignored);
    if (*to.begin() == kResultFolder && !fs::exists(dir_ / to, ignored)) {
      fs::remove(it->path(), ignored);
    }
  }
}

void claimResumableOutput(const fs::path& target, OutputKind kind, const OutputClaim& claim) {
  checkOutputDirectory(target, kind, claim);
  std::error_code error;
  fs::create_directories(target, error);
  if (error) {
    throw InputError(claim.option, 0, "",
                     target.string() + ": cannot create it: " + error.message());
  }
  if (outputKindOf(target) != kind) writeOutputMarker(target, kind);
}

}  // namespace kart
