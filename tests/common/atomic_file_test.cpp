#include "common/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/input_error.h"

namespace kart {
namespace {

std::string readAll(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("kart_atomic_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(AtomicFile, WritesAndReplaces) {
  const auto path = (dir_ / "out.txt").string();
  writeFileAtomically(path, [](std::ostream& out) { out << "first"; });
  writeFileAtomically(path, [](std::ostream& out) { out << "second"; });
  EXPECT_EQ(readAll(path), "second");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_),
                          std::filesystem::directory_iterator{}),
            1);
}

TEST_F(AtomicFile, FailedWriteKeepsOldContentAndLeavesNoTemporary) {
  const auto path = (dir_ / "out.txt").string();
  writeFileAtomically(path, [](std::ostream& out) { out << "kept"; });
  EXPECT_THROW(writeFileAtomically(path,
                                   [](std::ostream& out) {
                                     out << "half";
                                     throw std::runtime_error("killed");
                                   }),
               std::runtime_error);
  EXPECT_EQ(readAll(path), "kept");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_),
                          std::filesystem::directory_iterator{}),
            1);
}

TEST_F(AtomicFile, APendingFileIsInvisibleUntilCommittedAndAChildCanWriteIt) {
  const auto path = (dir_ / "video.mp4").string();
  {
    PendingFile file(path);
    if (file.pathForChild().rfind("/proc/self/fd/", 0) != 0) {
      GTEST_SKIP() << "this file system has no unnamed files (O_TMPFILE)";
    }
    // A child writes it by the path it is given, as ffmpeg does.
    const pid_t child = ::fork();
    if (child == 0) {
      std::ofstream out(file.pathForChild());
      out << "frames";
      out.close();
      ::_exit(out ? 0 : 1);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_EQ(WEXITSTATUS(status), 0);
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_),
                            std::filesystem::directory_iterator{}),
              0)
        << "a pending file has a name before its commit";
    file.commit();
  }
  EXPECT_EQ(readAll(path), "frames");
  // A process that dies with a pending file (as under SIGKILL) leaves nothing behind.
  const pid_t child = ::fork();
  if (child == 0) {
    PendingFile file((dir_ / "killed.mp4").string());
    const char text[] = "half";
    (void)!::write(file.descriptor(), text, sizeof text);
    ::_exit(0);  // no destructor, no commit
  }
  ::waitpid(child, nullptr, 0);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_),
                          std::filesystem::directory_iterator{}),
            1);
}

TEST_F(AtomicFile, MissingFolderIsAnInputError) {
  EXPECT_THROW(writeFileAtomically((dir_ / "no" / "such" / "out.txt").string(),
                                   [](std::ostream& out) { out << "x"; }),
               InputError);
}

}  // namespace
}  // namespace kart
