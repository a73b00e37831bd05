#pragma once
// Stopping on request: SIGINT and SIGTERM set a flag that long loops poll, so that the
// process unwinds (temporary outputs removed, nothing half-written left) and exits with
// 128 + the signal. A second signal ends the process at once (the default action).

#include <stdexcept>

namespace kart {

/// Thrown by throwIfInterrupted once a stop was asked: not an error of the input or a bug.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal);
  /// The signal that asked (SIGINT or SIGTERM).
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// Installs the handlers for SIGINT and SIGTERM (idempotent).
void installInterruptHandlers();

/// The signal that asked the process to stop, or 0.
int interruptSignal();

/// Throws Interrupted if a stop was asked; cheap enough for every control step.
void throwIfInterrupted();

}  // namespace kart
