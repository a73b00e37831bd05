#pragma once
// A child process (a campaign's run, a figure script, ffmpeg): run in its own process group
// (so that a timeout or a stop ends all it started), with its output appended to a log file
// or this process's, and killed if this process dies first (Linux's PR_SET_PDEATHSIG), so
// that a killed command leaves nothing writing behind it.

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace kart {

/// How a child ended.
struct ExitStatus {
  int code = 0;    ///< its exit code (when it exited)
  int signal = 0;  ///< the signal that ended it, 0 if it exited

  bool success() const { return signal == 0 && code == 0; }
  /// "exit code 2", "killed by signal 9 (Killed)".
  std::string describe() const;
};

/// How a child is started besides its arguments.
struct ChildOptions {
  /// Where its stdout and stderr go (appended); empty: this process's.
  std::string log_path;
  /// Its stdin is a pipe this process writes (ChildProcess::input), else /dev/null.
  bool pipe_input = false;
  /// Descriptors of this process the child keeps open under the same numbers.
  std::vector<int> inherit;
};

/// A running program. Destroying a still running one kills its process group.
class ChildProcess {
 public:
  /// Starts argv[0] (a path, or a name looked up on the PATH) with `argv`; stdout and stderr go to
  /// `log_path` (appended) or, if empty, to this process's. Throws std::runtime_error if it cannot
  /// fork.
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path);
  /// Starts argv[0] as `options` say. Throws std::runtime_error if it cannot fork.
  ChildProcess(const std::vector<std::string>& argv, const ChildOptions& options);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Its status if it has ended (reaped), without waiting.
  std::optional<ExitStatus> poll();
  /// Waits until it ends.
  ExitStatus wait();
  /// Sends `signal` to its process group (SIGTERM to ask, SIGKILL to make it stop).
  void signalGroup(int signal) const;
  /// The write end of its stdin (with ChildOptions::pipe_input), or -1.
  int input() const { return input_; }
  /// Closes its stdin (the end of its input).
  void closeInput();
  /// Waits until it ends, polling common/interrupt.h: on a stop request its group is killed
  /// and Interrupted thrown.
  ExitStatus waitInterruptibly();

 private:
  pid_t pid_ = -1;
  int input_ = -1;
  std::optional<ExitStatus> status_;
};

/// Runs `argv` to its end with stdout and stderr captured into `*output` (a program on the
/// PATH, like `sbatch`); exit code 127 if it cannot be run.
ExitStatus runCommand(const std::vector<std::string>& argv, std::string* output);

}  // namespace kart
