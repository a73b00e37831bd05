#pragma once
// Output directories that the user's files are safe from, written whole or not at all.
//
// Ownership: a command writes a directory only if it is new, empty, or carries the marker
// DIR/.kart-output naming the same kind of output (a race replaces a race, never a data set
// or a user's folder), and never inside another command's output unless it is that
// command's own step. Anything else is refused before any work, with one line.
//
// Whole or nothing: the files go into TARGET.kart-tmp.PID (marked as the output it will
// be); commit() exchanges it with the target in one atomic rename (renameat2 with
// RENAME_EXCHANGE) and removes the previous output. Where the file system cannot exchange,
// the previous output is moved to TARGET.kart-old.PID first; a run killed between the two
// renames leaves it there, and the next run into TARGET puts it back. Only marked
// temporaries of processes that are no longer alive are ever removed.

#include <filesystem>
#include <optional>
#include <string>

#include "common/enum_names.h"

namespace kart {

/// The command whose output a directory is, as its marker names it.
enum class OutputKind {
  kRace,        ///< kart race: a race run
  kSim,         ///< kart sim: an open-loop run
  kCollect,     ///< kart collect: a GP data set
  kTrain,       ///< kart train: a GP model and its training report
  kLearn,       ///< kart learn: learning rounds (resumable, written step by step)
  kExperiment,  ///< kart experiment: one campaign run (resumable)
  kCampaign,    ///< kart campaign: a sweep (resumable)
  kReport,      ///< kart report: figures and tables
  kFrames,      ///< kart render --frames: PNG frames
  kMintime,     ///< kart track mintime: a minimum-time lap
};

template <>
struct EnumNames<OutputKind> {
  static constexpr std::pair<OutputKind, std::string_view> kValues[] = {
      {OutputKind::kRace, "race"},         {OutputKind::kSim, "sim"},
      {OutputKind::kCollect, "collect"},   {OutputKind::kTrain, "train"},
      {OutputKind::kLearn, "learn"},       {OutputKind::kExperiment, "experiment"},
      {OutputKind::kCampaign, "campaign"}, {OutputKind::kReport, "report"},
      {OutputKind::kFrames, "frames"},     {OutputKind::kMintime, "mintime"}};
};

/// The file that marks a directory as a kart command's output: "kart-output/1 KIND".
inline constexpr const char* kOutputMarker = ".kart-output";

/// Where an output may go besides a fresh place.
struct OutputClaim {
  /// The option that named the target, for the error line ("--out").
  std::string option = "--out";
  /// The output of this process that the target is a step of (a learning run's round), or
  /// empty: the one kart output the target may lie inside.
  std::filesystem::path parent;
};

/// The kind that `dir`'s marker names; nullopt if it has none or one this version cannot
/// read (an older kart's, a user's file of that name).
std::optional<OutputKind> outputKindOf(const std::filesystem::path& dir);

/// Writes `dir`'s marker naming `kind` (atomically).
void writeOutputMarker(const std::filesystem::path& dir, OutputKind kind);

/// Throws InputError(claim.option, ...) naming `target` unless an output of `kind` may be
/// written there: no file in its way, its folder writable, `target` absent, an empty
/// directory or one marked as an output of `kind`, not inside another kart output (but
/// `claim.parent`, or the campaign whose run this process is), not inside a directory a
/// running campaign holds. Changes nothing.
void checkOutputDirectory(const std::filesystem::path& target, OutputKind kind,
                          const OutputClaim& claim);

/// Throws InputError(option, ...) naming `target` unless one output file may be written
/// there: not a directory, no file in the way of its folder, not inside a kart output
/// directory (whose next run would replace it) nor a running campaign's. Changes nothing.
void checkOutputFile(const std::filesystem::path& target, const std::string& option);

/// Finishes what killed runs left beside `target`: a previous output moved aside
/// (TARGET.kart-old.PID) is put back where the target is missing, and the marked temporaries
/// of dead processes are removed. Nothing unmarked is touched.
void recoverOutput(const std::filesystem::path& target);

/// Removes a marked output directory, its marker last, so that a removal cut short leaves
/// a directory still marked (and removable by recoverOutput).
void removeOutputTree(const std::filesystem::path& dir);

/// The output directory of one run of a command (`kart race --out DIR`), replaced whole.
class OutputDirectory {
 public:
  /// Recovers what killed runs left (recoverOutput), checks the target
  /// (checkOutputDirectory: InputError before any work), and creates this process's marked
  /// temporary directory, empty but for the marker.
  OutputDirectory(const std::string& target, OutputKind kind, OutputClaim claim = {});
  /// Removes the temporary directory unless commit() ran (an error, an interrupt).
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  /// Where the run writes: the temporary directory until commit(), the target after.
  const std::string& path() const { return path_; }
  /// The target directory.
  const std::string& target() const { return target_; }

  /// Puts what was written in the target's place in one step and removes the previous
  /// output. Throws InputError if it cannot; the previous output then stays in place.
  void commit();
  /// commit() as a step of a resumable command, recording the key of its inputs
  /// (stepComplete).
  void commitStep(const std::string& key);

 private:
  std::string target_;
  std::string path_;
  bool committed_ = false;
};

/// The file in a step's directory that holds the key of the inputs it was made from.
inline constexpr const char* kStepKeyFile = ".kart-step";

/// Whether `dir` is a complete step: an output of `kind` (committed whole, so every file of
/// it is there) made from inputs of `key` (OutputDirectory::commitStep).
bool stepComplete(const std::filesystem::path& dir, OutputKind kind, const std::string& key);

/// Files a resumable command publishes together (a learning run's tables and model, a
/// campaign's table and figures): written into DIR/result, an OutputDirectory committed
/// whole, and reached as DIR/NAME through relative links (NAME -> result/NAME) kept in step
/// with it. A reader of DIR/NAME sees one whole set, the previous or the new.
class ResultSet {
 public:
  /// Starts a new set of the resumable output `dir` (claimed as `kind`).
  ResultSet(const std::filesystem::path& dir, OutputKind kind);
  /// Where the set's files are written until commit().
  const std::string& path() const { return set_.path(); }
  /// Puts the set in place whole; then links DIR/NAME to each of its entries and removes the
  /// links into result/ whose entry it no longer has.
  void commit();

 private:
  std::filesystem::path dir_;
  OutputDirectory set_;
};

/// Claims `target` for a command that writes it in place, step by step, and resumes
/// (learn, experiment, campaign): checks it (checkOutputDirectory), creates it if it is
/// missing and writes its marker. Each step inside is an OutputDirectory with this target as
/// its OutputClaim::parent.
void claimResumableOutput(const std::filesystem::path& target, OutputKind kind,
                          const OutputClaim& claim = {});

}  // namespace kart
