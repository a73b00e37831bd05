#include "controller/hardware/realtime.h"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "common/input_error.h"

namespace kart {

void validateRealtimeSettings(const RealtimeSettings& settings, const std::string& source) {
  if (settings.priority < 0 || settings.priority > 99) {
    throw InputError(source, 0, "priority", "must be 0 (normal scheduling) to 99");
  }
}

std::string applyRealtimeSettings(const RealtimeSettings& settings) {
  validateRealtimeSettings(settings, "realtime settings");
  std::string done;
  if (settings.priority > 0) {
    sched_param param{};
    param.sched_priority = settings.priority;
    if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
      throw std::runtime_error("realtime.priority " + std::to_string(settings.priority) +
                               ": SCHED_FIFO refused (" + std::strerror(errno) +
                               "; needs CAP_SYS_NICE or an rtprio limit)");
    }
    done = "SCHED_FIFO priority " + std::to_string(settings.priority);
  }
  if (settings.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      throw std::runtime_error(std::string("realtime.lock_memory: mlockall refused (") +
                               std::strerror(errno) + "; needs CAP_IPC_LOCK or a memlock limit)");
    }
    done += done.empty() ? "memory locked" : ", memory locked";
  }
  return done.empty() ? "normal scheduling" : done;
}

}  // namespace kart
