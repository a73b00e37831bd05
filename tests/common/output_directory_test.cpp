#include "common/output_directory.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/interrupt.h"
#include "tests/test_util/input_error_assertions.h"

namespace kart {
namespace {
namespace fs = std::filesystem;

class OutputDirectoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) /
            ("kart_output_directory_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  std::string path(const std::string& name) const { return (root_ / name).string(); }
  static std::string read(const std::string& file) {
    std::ifstream in(file);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  fs::path root_;
};

TEST_F(OutputDirectoryTest, WritesAsideAndCommitReplacesThePreviousRunWhole) {
  const std::string target = path("run");
  {
    OutputDirectory first(target);
    EXPECT_NE(first.path(), target);
    std::ofstream(fs::path(first.path()) / "summary.json") << "first";
    std::ofstream(fs::path(first.path()) / "only_first.csv") << "x";
    EXPECT_FALSE(fs::exists(target));  // nothing in place before commit()
    first.commit();
    EXPECT_EQ(first.path(), target);
  }
  EXPECT_EQ(read(target + "/summary.json"), "first");
  {
    OutputDirectory second(target);
    std::ofstream(fs::path(second.path()) / "summary.json") << "second";
    EXPECT_EQ(read(target + "/summary.json"), "first");  // untouched while the run goes on
    second.commit();
  }
  EXPECT_EQ(read(target + "/summary.json"), "second");
  EXPECT_FALSE(fs::exists(target + "/only_first.csv")) << "the directory mixes two runs";
  EXPECT_TRUE(fs::exists(target + "/" + kOutputMarker));
  EXPECT_EQ(std::distance(fs::directory_iterator(root_), fs::directory_iterator()), 1);
}

TEST_F(OutputDirectoryTest, WithoutCommitNothingIsLeftAndThePreviousRunStays) {
  const std::string target = path("run");
  {
    OutputDirectory first(target);
    std::ofstream(fs::path(first.path()) / "summary.json") << "kept";
    first.commit();
  }
  std::string written;
  try {
    OutputDirectory failed(target);
    written = failed.path();
    std::ofstream(fs::path(written) / "summary.json") << "half";
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(written));
  EXPECT_EQ(read(target + "/summary.json"), "kept");
}

TEST_F(OutputDirectoryTest, TemporariesOfDeadProcessesAreRemovedAndLiveOnesKept) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // dead and reaped: its pid names no process
  const std::string dead = path("run.tmp." + std::to_string(child));
  const std::string dead_aside = path("run.old." + std::to_string(child));
  const std::string live = path("run.tmp.1");  // init lives
  const std::string other = path("run.tmp.notapid");
  for (const auto& dir : {dead, dead_aside, live, other}) fs::create_directories(dir);
  OutputDirectory out(path("run"));
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(dead_aside));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
}

TEST_F(OutputDirectoryTest, RefusesBeforeAnyWorkWhatItCannotOrMustNotWrite) {
  std::ofstream(path("file")) << "x";
  test::expectInputError([&] { OutputDirectory out(path("file")); },
                         {"--out", 0, "", path("file") + " is a file, not a directory"});
  test::expectInputError(
      [&] { OutputDirectory out(path("file") + "/run"); },
      {"--out", 0, "", path("file") + "/run lies under the file " + path("file")});
  fs::create_directories(path("thesis"));
  std::ofstream(path("thesis") + "/chapter.tex") << "x";
  test::expectInputError([&] { OutputDirectory out(path("thesis"), "--frames"); },
                         {"--frames", 0, "",
                          path("thesis") + " exists and holds no earlier kart run (no " +
                              kOutputMarker + " or summary.json): give a new directory"});
  EXPECT_TRUE(fs::exists(path("thesis") + "/chapter.tex"));
  EXPECT_NO_THROW(OutputDirectory(path("empty_is_fine")));
  fs::create_directories(path("empty"));
  EXPECT_NO_THROW(OutputDirectory(path("empty")));
}

TEST(Interrupt, ASignalIsReportedAtTheNextPollAndASecondOneWouldEndTheProcess) {
  installInterruptHandlers();
  EXPECT_EQ(interruptSignal(), 0);
  EXPECT_NO_THROW(throwIfInterrupted());
  std::raise(SIGTERM);
  EXPECT_EQ(interruptSignal(), SIGTERM);
  try {
    throwIfInterrupted();
    ADD_FAILURE() << "no Interrupted";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGTERM);
    EXPECT_STREQ(e.what(), "interrupted by Terminated");
  }
  struct sigaction now {};
  ::sigaction(SIGTERM, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
}

}  // namespace
}  // namespace kart
