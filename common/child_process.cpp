#include "common/child_process.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "common/interrupt.h"

namespace kart {
namespace {

ExitStatus fromWaitStatus(int status) {
  ExitStatus exit;
  if (WIFSIGNALED(status)) {
    exit.signal = WTERMSIG(status);
  } else {
    exit.code = WEXITSTATUS(status);
  }
  return exit;
}

}  // namespace

std::string ExitStatus::describe() const {
  if (signal != 0) {
    return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
  }
  return "exit code " + std::to_string(code);
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::string& log_path)
    : ChildProcess(argv, ChildOptions{log_path, false, {}}) {}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const ChildOptions& options) {
  std::vector<std::string> copies = argv;
  std::vector<char*> args;
  args.reserve(copies.size() + 1);
  for (std::string& a : copies) args.push_back(a.data());
  args.push_back(nullptr);
  int pipe_fds[2] = {-1, -1};
  if (options.pipe_input && pipe2(pipe_fds, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("cannot create a pipe: ") + std::strerror(errno));
  }
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error(std::string("cannot fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    // The child: only async-signal-safe calls until exec.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
    if (options.pipe_input) {
      dup2(pipe_fds[0], STDIN_FILENO);
    } else {
      const int null_fd = open("/dev/null", O_RDONLY);
      if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
    }
    for (const int fd : options.inherit) fcntl(fd, F_SETFD, 0);
    if (!options.log_path.empty()) {
      const int log_fd = open(options.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (log_fd < 0) _exit(126);
      dup2(log_fd, STDOUT_FILENO);
      dup2(log_fd, STDERR_FILENO);
    }
    execvp(args[0], args.data());
    const char message[] = "cannot execute the program\n";
    (void)!write(STDERR_FILENO, message, sizeof message - 1);
    _exit(127);
  }
  setpgid(pid_, pid_);  // also here, so that signalGroup works before the child ran
  if (options.pipe_input) {
    close(pipe_fds[0]);
    input_ = pipe_fds[1];
  }
}

void ChildProcess::closeInput() {
  if (input_ >= 0) close(input_);
  input_ = -1;
}

ExitStatus ChildProcess::waitInterruptibly() {
  while (!poll()) {
    if (interruptSignal() != 0) {
      signalGroup(SIGKILL);
      wait();
      throwIfInterrupted();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return *status_;
}

ChildProcess::~ChildProcess() {
  closeInput();
  if (!status_) {
    signalGroup(SIGKILL);
    wait();
  }
}

std::optional<ExitStatus> ChildProcess::poll() {
  if (status_) return status_;
  int status = 0;
  const pid_t done = waitpid(pid_, &status, WNOHANG);
  if (done == pid_) status_ = fromWaitStatus(status);
  return status_;
}

ExitStatus ChildProcess::wait() {
  while (!status_) {
    int status = 0;
    const pid_t done = waitpid(pid_, &status, 0);
    if (done == pid_) {
      status_ = fromWaitStatus(status);
    } else if (done < 0 && errno != EINTR) {
      status_ = ExitStatus{127, 0};
    }
  }
  return *status_;
}

void ChildProcess::signalGroup(int signal) const {
  if (!status_) kill(-pid_, signal);
}

ExitStatus runCommand(const std::vector<std::string>& argv, std::string* output) {
  char path[] = "/tmp/kart_command_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) {
    throw std::runtime_error(std::string("cannot create a temporary file: ") +
                             std::strerror(errno));
  }
  close(fd);
  ExitStatus status;
  {
    ChildProcess child(argv, path);
    status = child.wait();
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  *output = text.str();
  unlink(path);
  return status;
}

}  // namespace kart
