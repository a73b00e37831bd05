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

  /// The number of entries in the test's folder.
  long entries() const {
    return std::distance(fs::directory_iterator(root_), fs::directory_iterator());
  }
  /// A process id that names no process: a child that has exited and been reaped.
  static pid_t deadPid() {
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    ::waitpid(child, nullptr, 0);
    return child;
  }

  fs::path root_;
  std::error_code error_;
};

TEST_F(OutputDirectoryTest, WritesAsideAndCommitReplacesThePreviousRunWhole) {
  const std::string target = path("run");
  {
    OutputDirectory first(target, OutputKind::kRace);
    EXPECT_NE(first.path(), target);
    std::ofstream(fs::path(first.path()) / "summary.json") << "first";
    std::ofstream(fs::path(first.path()) / "only_first.csv") << "x";
    EXPECT_FALSE(fs::exists(target));  // nothing in place before commit()
    first.commit();
    EXPECT_EQ(first.path(), target);
  }
  EXPECT_EQ(read(target + "/summary.json"), "first");
  EXPECT_EQ(outputKindOf(target), OutputKind::kRace);
  {
    OutputDirectory second(target, OutputKind::kRace);
    std::ofstream(fs::path(second.path()) / "summary.json") << "second";
    EXPECT_EQ(read(target + "/summary.json"), "first");  // untouched while the run goes on
    second.commit();
  }
  EXPECT_EQ(read(target + "/summary.json"), "second");
  EXPECT_FALSE(fs::exists(target + "/only_first.csv")) << "the directory mixes two runs";
  EXPECT_EQ(outputKindOf(target), OutputKind::kRace);
  EXPECT_EQ(entries(), 1) << "the previous output or a temporary is left beside the target";
}

TEST_F(OutputDirectoryTest, WithoutCommitNothingIsLeftAndThePreviousRunStays) {
  const std::string target = path("run");
  {
    OutputDirectory first(target, OutputKind::kCollect);
    std::ofstream(fs::path(first.path()) / "summary.json") << "kept";
    first.commit();
  }
  std::string written;
  try {
    OutputDirectory failed(target, OutputKind::kCollect);
    written = failed.path();
    std::ofstream(fs::path(written) / "summary.json") << "half";
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(written));
  EXPECT_EQ(read(target + "/summary.json"), "kept");
  EXPECT_EQ(entries(), 1);
}

TEST_F(OutputDirectoryTest, OnlyMarkedTemporariesOfDeadProcessesAreRemoved) {
  const std::string dead = std::to_string(deadPid());
  const std::string marked_dead = path("run.kart-tmp." + dead);
  const std::string unmarked_dead = path("run.kart-tmp.1" + dead);  // no marker: not ours
  const std::string users_tmp = path("run.tmp." + dead);            // another tool's name
  const std::string marked_live = path("run.kart-tmp.1");           // init lives
  for (const auto& dir : {marked_dead, unmarked_dead, users_tmp, marked_live}) {
    fs::create_directories(dir);
    std::ofstream(dir + "/data.csv") << "x";
  }
  writeOutputMarker(marked_dead, OutputKind::kRace);
  writeOutputMarker(users_tmp, OutputKind::kRace);
  writeOutputMarker(marked_live, OutputKind::kRace);
  OutputDirectory out(path("run"), OutputKind::kRace);
  EXPECT_FALSE(fs::exists(marked_dead));
  EXPECT_TRUE(fs::exists(unmarked_dead + "/data.csv"));
  EXPECT_TRUE(fs::exists(users_tmp + "/data.csv"));
  EXPECT_TRUE(fs::exists(marked_live + "/data.csv"));
}

TEST_F(OutputDirectoryTest, APreviousOutputLeftAsideByAKilledCommitIsPutBack) {
  // The state a run killed between the two renames of a commit leaves where the file system
  // cannot exchange directories: the previous output aside, the new one in its temporary.
  const std::string dead = std::to_string(deadPid());
  const std::string aside = path("run.kart-old." + dead);
  const std::string written = path("run.kart-tmp." + dead);
  for (const auto& [dir, text] : {std::pair{aside, "previous"}, std::pair{written, "new"}}) {
    fs::create_directories(dir);
    writeOutputMarker(dir, OutputKind::kRace);
    std::ofstream(dir + "/summary.json") << text;
  }
  recoverOutput(path("run"));
  EXPECT_EQ(read(path("run") + "/summary.json"), "previous");
  EXPECT_EQ(entries(), 1);
  // With the target in place, an aside copy is a superseded output: removed.
  fs::create_directories(aside);
  writeOutputMarker(aside, OutputKind::kRace);
  recoverOutput(path("run"));
  EXPECT_FALSE(fs::exists(aside));
  EXPECT_EQ(read(path("run") + "/summary.json"), "previous");
}

TEST_F(OutputDirectoryTest, RefusesBeforeAnyWorkWhatItCannotOrMustNotWrite) {
  std::ofstream(path("file")) << "x";
  test::expectInputError([&] { OutputDirectory out(path("file"), OutputKind::kRace); },
                         {"--out", 0, "", path("file") + " is a file, not a directory"});
  test::expectInputError(
      [&] { OutputDirectory out(path("file") + "/run", OutputKind::kRace); },
      {"--out", 0, "", path("file") + "/run lies under the file " + path("file")});
  fs::create_directories(path("thesis"));
  std::ofstream(path("thesis") + "/chapter.tex") << "x";
  test::expectInputError(
      [&] {
        OutputDirectory out(path("thesis"), OutputKind::kFrames, {"--frames", {}});
      },
      {"--frames", 0, "",
       path("thesis") + " holds files that no kart frames wrote (it has no " + kOutputMarker +
           "): give a new or empty directory"});
  EXPECT_TRUE(fs::exists(path("thesis") + "/chapter.tex"));
  // A run summary alone (an older kart's run, or a user's file of that name) proves nothing.
  std::ofstream(path("thesis") + "/summary.json") << "{}";
  test::expectInputError([&] { OutputDirectory out(path("thesis"), OutputKind::kRace); },
                         {"--out", 0, "", "holds files that no kart race wrote"});
  EXPECT_NO_THROW(OutputDirectory(path("new_is_fine"), OutputKind::kRace));
  fs::create_directories(path("empty"));
  EXPECT_NO_THROW(OutputDirectory(path("empty"), OutputKind::kRace));
  EXPECT_EQ(entries(), 3) << "a refusal or an uncommitted output left something";
}

TEST_F(OutputDirectoryTest, AnOutputOfOneKindIsNeverReplacedByAnotherNorWrittenInside) {
  {
    OutputDirectory race(path("run"), OutputKind::kRace);
    race.commit();
  }
  test::expectInputError(
      [&] { OutputDirectory out(path("run"), OutputKind::kReport); },
      {"--out", 0, "", path("run") + " is the output of a kart race, not of a kart report"});
  test::expectInputError([&] { OutputDirectory out(path("run/figures"), OutputKind::kReport); },
                         {"--out", 0, "",
                          path("run/figures") + " lies inside " + path("run") +
                              ", the output of a kart race, which its next run replaces"});
  test::expectInputError([&] { claimResumableOutput(path("run"), OutputKind::kCampaign); },
                         {"--out", 0, "", "is the output of a kart race, not of a kart campaign"});
  // A step of a resumable output may lie inside it when the output is named as its parent.
  claimResumableOutput(path("learning"), OutputKind::kLearn);
  test::expectInputError(
      [&] { OutputDirectory out(path("learning/round_0/race"), OutputKind::kRace); },
      {"--out", 0, "", "lies inside"});
  OutputDirectory step(path("learning/round_0/race"), OutputKind::kRace,
                       {"--out", path("learning")});
  step.commit();
  EXPECT_EQ(outputKindOf(path("learning/round_0/race")), OutputKind::kRace);
}

TEST_F(OutputDirectoryTest, AStepIsCompleteOnlyWithTheKeyOfItsInputs) {
  EXPECT_FALSE(stepComplete(path("step"), OutputKind::kCollect, "abc"));
  {
    OutputDirectory step(path("step"), OutputKind::kCollect);
    std::ofstream(fs::path(step.path()) / "dataset.csv") << "x";
    EXPECT_FALSE(stepComplete(step.path(), OutputKind::kCollect, "abc"));
    step.commitStep("abc");
  }
  EXPECT_TRUE(stepComplete(path("step"), OutputKind::kCollect, "abc"));
  EXPECT_FALSE(stepComplete(path("step"), OutputKind::kCollect, "abd"));
  EXPECT_FALSE(stepComplete(path("step"), OutputKind::kRace, "abc"));
}

TEST_F(OutputDirectoryTest, AResultSetIsReplacedWholeAndReachedThroughLinks) {
  claimResumableOutput(path("learn"), OutputKind::kLearn);
  {
    ResultSet first(path("learn"), OutputKind::kLearn);
    std::ofstream(fs::path(first.path()) / "rounds.csv") << "first";
    std::ofstream(fs::path(first.path()) / "rounds.png") << "figure";
    first.commit();
  }
  EXPECT_EQ(read(path("learn/rounds.csv")), "first");
  EXPECT_TRUE(fs::is_symlink(path("learn/rounds.csv")));
  EXPECT_EQ(fs::read_symlink(path("learn/rounds.csv")), fs::path("result/rounds.csv"));
  {
    ResultSet second(path("learn"), OutputKind::kLearn);
    std::ofstream(fs::path(second.path()) / "rounds.csv") << "second";
    EXPECT_EQ(read(path("learn/rounds.csv")), "first");
    second.commit();
  }
  EXPECT_EQ(read(path("learn/rounds.csv")), "second");
  EXPECT_FALSE(fs::exists(path("learn/rounds.png"), error_));
  EXPECT_FALSE(fs::is_symlink(path("learn/rounds.png"))) << "a link to an entry now gone";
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
