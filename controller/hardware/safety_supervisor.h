#pragma once
// The last line between the controller and a real kart: it checks every observation before
// the controller sees it (finite, in range, newer than the last), and every command before
// it leaves (clamped to the actuator ranges and rate limits, never NaN). With no fresh
// observation within its timeout, or after repeated solver failures, it sends the safe
// command instead: brake, hold the steering, no torque vectoring. Every such event is
// counted. No middleware here: the ROS adapter and the simulator tests use it alike.

#include <optional>
#include <string>

#include "common/range.h"
#include "controller/vehicle_interface.h"

namespace kart {

/// What the supervisor accepts and enforces.
struct SupervisorSettings {
  /// An observation older than this is stale [s]. It must exceed the state estimate's period
  /// (with its jitter); with estimates at 100 Hz and control at 20 Hz, 0.06 s makes the safe
  /// command go out at the latest two control periods after the first missing message.
  double observation_timeout_s = 0.06;
  /// Solver failures in a row that make the safe command (the controller's own fallback
  /// drives until then).
  int max_solver_failures = 3;
  double safe_deceleration_mps2 = 3.0;      ///< braking of the safe command [m/s^2]
  double max_speed_m_per_s = 30.0;          ///< |vx| beyond this is not believed [m/s]
  double max_lateral_speed_m_per_s = 10.0;  ///< |vy| [m/s]
  double max_yaw_rate_rad_per_s = 6.0;      ///< |yaw rate| [rad/s]
  double max_acceleration_mps2 = 50.0;      ///< |ax|, |ay| (IMU) [m/s^2]
  double max_position_m = 1.0e4;            ///< |x|, |y| from the map origin [m]
  double acc_rate_max = 100.0;              ///< |d acc / dt| of the commands sent [m/s^3]
  double steer_rate_max = 4.0;              ///< |d steer / dt| [rad/s] (the column's slew rate)
  double tv_rate_max = 40.0;                ///< |d tv / dt| [m/s^3]

  template <class Visitor>
  void visit(Visitor& v) {
    v("observation_timeout_s", observation_timeout_s, "an older observation is stale [s]",
      Range::above(0, 10));
    v("max_solver_failures", max_solver_failures, "failed solves in a row before the safe command",
      Range{1, 1000});
    v("safe_deceleration_mps2", safe_deceleration_mps2, "braking of the safe command [m/s^2]",
      Range::above(0, 50));
    v("max_speed_m_per_s", max_speed_m_per_s, "|vx| believed at most [m/s]", Range::above(0, 100));
    v("max_lateral_speed_m_per_s", max_lateral_speed_m_per_s, "|vy| believed at most [m/s]",
      Range::above(0, 100));
    v("max_yaw_rate_rad_per_s", max_yaw_rate_rad_per_s, "|yaw rate| believed at most [rad/s]",
      Range::above(0, 100));
    v("max_acceleration_mps2", max_acceleration_mps2, "|ax|, |ay| believed at most [m/s^2]",
      Range::above(0, 1000));
    v("max_position_m", max_position_m, "|x|, |y| believed at most [m]", Range::above(0, 1e6));
    v("acc_rate_max", acc_rate_max, "|d acc/dt| of the commands sent [m/s^3]",
      Range::above(0, 1e4));
    v("steer_rate_max", steer_rate_max, "|d steer/dt| of the commands sent [rad/s]",
      Range::above(0, 1e3));
    v("tv_rate_max", tv_rate_max, "|d tv/dt| of the commands sent [m/s^3]", Range::above(0, 1e4));
  }
};

/// Throws InputError naming `source` and the field for settings that supervise nothing.
void validateSupervisorSettings(const SupervisorSettings& settings, const std::string& source);

/// What the supervisor made of an observation.
enum class ObservationVerdict {
  kAccepted,    ///< the new latest observation
  kNotFinite,   ///< a NaN or infinite field: rejected
  kOutOfRange,  ///< a field beyond its believable range: rejected
  /// Not newer than the latest accepted one (a repeat, time going back, or stamped -infinity:
  /// nothing received yet): ignored.
  kNotNewer,
};

/// Why a command was not the controller's own.
enum class SafeReason {
  kNone,            ///< the controller's command (limited) was sent
  kStale,           ///< no fresh observation
  kSolverFailures,  ///< too many solver failures in a row
  kNoCommand,       ///< the controller gave no command, or a non-finite one
};

/// What became of the controller's solve in a control period.
enum class SolveOutcome {
  kNotRun,     ///< no solve (no fresh observation to solve from): the failure count stands
  kSucceeded,  ///< a fresh plan: ends a run of failures
  kFailed,     ///< no fresh plan, or the controller's own safe stop
};

/// The counts of everything the supervisor did.
struct SupervisorEvents {
  int accepted = 0;          ///< observations accepted
  int not_finite = 0;        ///< observations rejected for a NaN or infinity
  int out_of_range = 0;      ///< observations rejected for a field out of range
  int not_newer = 0;         ///< observations ignored as not newer
  int solver_failures = 0;   ///< failed solves reported
  int stale_commands = 0;    ///< safe commands for want of a fresh observation
  int failure_commands = 0;  ///< safe commands for repeated solver failures
  int no_command = 0;        ///< safe commands for a missing or non-finite request
  int clamped = 0;           ///< commands clamped to the actuator ranges
  int rate_limited = 0;      ///< commands slowed to the rate limits
};

/// One instance per kart and run. Not thread-safe: the control loop calls it.
class SafetySupervisor {
 public:
  SafetySupervisor(const SupervisorSettings& settings, const CommandLimits& limits);

  /// Checks an observation as it arrives; an accepted one becomes the latest.
  ObservationVerdict offer(const Observation& observation);
  /// The latest accepted observation, if it is no older than the timeout at `now` [s].
  std::optional<Observation> fresh(double now) const;

  /// The command to send at `now` [s]: `requested` (the controller's, absent if it made
  /// none), unless there is no fresh observation, `solve` has failed too many times in a row
  /// (periods without a solve neither add to the run nor end it), or the request is absent or
  /// not finite; then the safe command. Either
  /// is clamped to the ranges and to the rate limits from the last command sent, so what it
  /// returns is always finite and within the limits.
  Command command(double now, const std::optional<Command>& requested, SolveOutcome solve);

  /// Why the last command was the safe one (kNone: it was not).
  SafeReason lastReason() const { return last_reason_; }
  const SupervisorEvents& events() const { return events_; }
  const SupervisorSettings& settings() const { return settings_; }

 private:
  bool inRange(const Observation& o) const;

  SupervisorSettings settings_;
  CommandLimits limits_;
  std::optional<Observation> latest_;
  Command last_sent_;
  std::optional<double> last_sent_time_;
  int consecutive_failures_ = 0;
  SafeReason last_reason_ = SafeReason::kNone;
  SupervisorEvents events_;
};

/// A reason as a word for logs ("none", "stale", "solver_failures", "no_command").
std::string toString(SafeReason reason);

}  // namespace kart
