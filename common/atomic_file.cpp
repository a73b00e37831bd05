#include "common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ext/stdio_filebuf.h>
#include <filesystem>
#include <fstream>

#include "common/input_error.h"

namespace kart {
namespace {

/// The folder `path` lies in ("." for a bare name).
std::string folderOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

/// Whether a descriptor can be given a name through /proc (linkat of an unnamed file).
bool procMounted() {
  static const bool mounted = ::access("/proc/self/fd", F_OK) == 0;
  return mounted;
}

}  // namespace

PendingFile::PendingFile(std::string target) : target_(std::move(target)) {
  if (procMounted()) fd_ = ::open(folderOf(target_).c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    named_ = target_ + ".kart-tmp." + std::to_string(::getpid());
    fd_ = ::open(named_.c_str(), O_CREAT | O_TRUNC | O_RDWR | O_CLOEXEC, 0666);
    if (fd_ < 0) {
      const std::string reason = std::strerror(errno);
      named_.clear();
      throw InputError(target_, 0, "", "cannot write file: " + reason);
    }
  }
}

PendingFile::~PendingFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !named_.empty()) ::unlink(named_.c_str());
}

std::string PendingFile::pathForChild() const {
  return named_.empty() ? "/proc/self/fd/" + std::to_string(fd_) : named_;
}

void PendingFile::commit() {
  if (committed_) return;
  std::string from = named_;
  if (from.empty()) {
    // An unnamed file gets a temporary name first: rename is what replaces atomically.
    from = target_ + ".kart-tmp." + std::to_string(::getpid());
    ::unlink(from.c_str());
    const std::string self = "/proc/self/fd/" + std::to_string(fd_);
    if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, from.c_str(), AT_SYMLINK_FOLLOW) != 0) {
      throw InputError(target_, 0, "",
                       std::string("cannot name the file: ") + std::strerror(errno));
    }
    named_ = from;
  }
  if (::rename(from.c_str(), target_.c_str()) != 0) {
    throw InputError(target_, 0, "",
                     std::string("cannot rename temporary file: ") + std::strerror(errno));
  }
  committed_ = true;
}

void PendingFile::write(const std::function<void(std::ostream&)>& fill) {
  const int fd = ::dup(fd_);
  if (fd < 0) throw InputError(target_, 0, "", "cannot write file: out of file descriptors");
  __gnu_cxx::stdio_filebuf<char> buffer(fd, std::ios::out | std::ios::binary, 1 << 16);
  std::ostream out(&buffer);
  fill(out);
  out.flush();
  if (!out || buffer.close() == nullptr) {
    throw InputError(named_.empty() ? target_ : named_, 0, "", "write failed (disk full?)");
  }
}

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  PendingFile file(path);
  file.write(write);
  file.commit();
}

void copyFileAtomically(const std::string& from, const std::string& to) {
  std::ifstream in(from, std::ios::binary);
  if (!in) throw InputError(from, 0, "", "cannot open file");
  writeFileAtomically(to, [&in](std::ostream& out) { out << in.rdbuf(); });
}

}  // namespace kart
