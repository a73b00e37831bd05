#include "controller/hardware/safety_supervisor.h"

#include <algorithm>
#include <cmath>

#include "common/config.h"
#include "common/input_error.h"

namespace kart {

void validateSupervisorSettings(const SupervisorSettings& s, const std::string& source) {
  checkRanges(s, source);
}

std::string toString(SafeReason reason) {
  switch (reason) {
    case SafeReason::kNone:
      return "none";
    case SafeReason::kStale:
      return "stale";
    case SafeReason::kSolverFailures:
      return "solver_failures";
    case SafeReason::kNoCommand:
      return "no_command";
  }
  return "unknown";
}

SafetySupervisor::SafetySupervisor(const SupervisorSettings& settings, const CommandLimits& limits)
    : settings_(settings), limits_(limits) {
  validateSupervisorSettings(settings_, "supervisor settings");
}

bool SafetySupervisor::inRange(const Observation& o) const {
  const SupervisorSettings& s = settings_;
  return std::abs(o.x) <= s.max_position_m && std::abs(o.y) <= s.max_position_m &&
         std::abs(o.vx) <= s.max_speed_m_per_s && std::abs(o.vy) <= s.max_lateral_speed_m_per_s &&
         std::abs(o.yaw_rate) <= s.max_yaw_rate_rad_per_s &&
         std::abs(o.ax) <= s.max_acceleration_mps2 && std::abs(o.ay) <= s.max_acceleration_mps2;
}

ObservationVerdict SafetySupervisor::offer(const Observation& observation) {
  // "Nothing yet" (a vehicle with no message so far stamps its observation -infinity).
  if (std::isinf(observation.time) && observation.time < 0.0) {
    ++events_.not_newer;
    return ObservationVerdict::kNotNewer;
  }
  if (!isFinite(observation)) {
    ++events_.not_finite;
    return ObservationVerdict::kNotFinite;
  }
  if (!inRange(observation)) {
    ++events_.out_of_range;
    return ObservationVerdict::kOutOfRange;
  }
  if (latest_ && observation.time <= latest_->time) {
    ++events_.not_newer;
    return ObservationVerdict::kNotNewer;
  }
  latest_ = observation;
  ++events_.accepted;
  return ObservationVerdict::kAccepted;
}

std::optional<Observation> SafetySupervisor::fresh(double now) const {
  if (!latest_ || !(now - latest_->time <= settings_.observation_timeout_s)) return std::nullopt;
  return latest_;
}

Command SafetySupervisor::command(double now, const std::optional<Command>& requested,
                                  SolveOutcome solve) {
  if (solve == SolveOutcome::kFailed) {
    ++events_.solver_failures;
    ++consecutive_failures_;
  } else if (solve == SolveOutcome::kSucceeded) {
    consecutive_failures_ = 0;
  }
  last_reason_ = SafeReason::kNone;
  if (!fresh(now)) {
    last_reason_ = SafeReason::kStale;
    ++events_.stale_commands;
  } else if (consecutive_failures_ >= settings_.max_solver_failures) {
    last_reason_ = SafeReason::kSolverFailures;
    ++events_.failure_commands;
  } else if (!requested || !isFinite(*requested)) {
    last_reason_ = SafeReason::kNoCommand;
    ++events_.no_command;
  }
  const Command wanted = last_reason_ == SafeReason::kNone
                             ? *requested
                             : Command{-settings_.safe_deceleration_mps2, last_sent_.steer, 0.0};
  CommandCheck check = CommandCheck::kAccepted;
  Command out = safeCommand(wanted, last_sent_, limits_, &check);
  if (check == CommandCheck::kClamped) ++events_.clamped;
  // The rate limits, over the time since the last command (nothing to limit against before
  // the first; a clock that did not move allows no change).
  if (last_sent_time_) {
    const double dt = std::max(0.0, now - *last_sent_time_);
    const auto limit = [&](double value, double previous, double rate) {
      return std::clamp(value, previous - rate * dt, previous + rate * dt);
    };
    const Command limited{limit(out.acc, last_sent_.acc, settings_.acc_rate_max),
                          limit(out.steer, last_sent_.steer, settings_.steer_rate_max),
                          limit(out.tv, last_sent_.tv, settings_.tv_rate_max)};
    if (limited.acc != out.acc || limited.steer != out.steer || limited.tv != out.tv) {
      ++events_.rate_limited;
    }
    out = limited;
  }
  last_sent_ = out;
  last_sent_time_ = now;
  return out;
}

}  // namespace kart
