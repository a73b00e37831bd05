#pragma once
// Real-time scheduling for the deployed control loop (POSIX): the calling thread at a
// SCHED_FIFO priority, so that nothing of normal priority preempts the control step, and
// the process's memory locked, so that the loop takes no page fault.

#include <string>

namespace kart {

/// How the control loop's thread is scheduled.
struct RealtimeSettings {
  int priority = 0;          ///< > 0: SCHED_FIFO at this priority (1-99); 0: normal scheduling
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)

  template <class Visitor>
  void visit(Visitor& v) {
    v("priority", priority, "> 0: SCHED_FIFO at this priority (1-99); 0: normal scheduling");
    v("lock_memory", lock_memory, "lock the process's memory (mlockall): no page faults");
  }
};

/// Throws InputError naming `source` for a priority out of 0-99.
void validateRealtimeSettings(const RealtimeSettings& settings, const std::string& source);

/// Applies `settings` to the calling thread and the process; what it did, as one line
/// ("normal scheduling" if nothing). Throws std::runtime_error, saying what is missing
/// (CAP_SYS_NICE, an rtprio or memlock limit), if the system refuses.
std::string applyRealtimeSettings(const RealtimeSettings& settings);

}  // namespace kart
