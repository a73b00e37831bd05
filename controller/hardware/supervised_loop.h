#pragma once
// The deployed control loop: once per control period, read the vehicle, let the safety
// supervisor check the observation, step the NMPC on a fresh one (its feedback phase), send
// what the supervisor allows, then let the NMPC prepare the next step; with the wall time
// of each step held against the period (deadline misses counted). The vehicle is anything behind
// the vehicle interface: the ROS adapter on the kart, the simulator in tests.

#include <functional>
#include <optional>

#include "controller/hardware/safety_supervisor.h"
#include "controller/nmpc.h"
#include "controller/vehicle_interface.h"

namespace kart {

/// What one period of the loop did.
struct LoopStep {
  double time = 0.0;  ///< the vehicle clock at the step [s]
  ObservationVerdict verdict = ObservationVerdict::kAccepted;  ///< of the observation read
  std::optional<Observation> observation;  ///< the fresh observation the controller ran on
  std::optional<NmpcStep> nmpc;            ///< the controller's step, if a fresh observation ran it
  bool solver_failed = false;  ///< the solve failed (no fresh plan), or the controller stopped
  Command sent;                ///< what went to the vehicle
  SafeReason reason = SafeReason::kNone;  ///< why that was the safe command, if it was
  /// Wall time of the step [s]: from the read to the send (latency_s), then the controller's
  /// preparation of the next step (NmpcController::prepare).
  double compute_s = 0.0;
  double latency_s = 0.0;        ///< from the read to the send [s]
  bool deadline_missed = false;  ///< compute_s longer than the period
};

/// Calls `step` at every tick (multiple of `period_s` on the vehicle clock) after
/// `*last_tick` (or from now, if none) until the clock reaches `end` [s], waiting for each,
/// and sets `*last_tick`; a step that overran skips the ticks it missed.
void runOnTicks(VehicleInterface& vehicle, double period_s, std::optional<double>* last_tick,
                double end, const std::function<void()>& step);

/// Runs an NMPC behind a supervisor. Holds references to all three, which must outlive it.
class SupervisedLoop {
 public:
  SupervisedLoop(VehicleInterface& vehicle, NmpcController& controller,
                 SafetySupervisor& supervisor, double period_s);

  /// One period at the vehicle's current time.
  LoopStep step();
  /// Steps at every tick (multiple of the period) after the last one run() stepped at, until
  /// the vehicle clock reaches `end` [s], waiting for each and calling `on_step` after it; a
  /// step that overran skips the ticks it missed.
  void run(double end, const std::function<void(const LoopStep&)>& on_step = {});

  int deadlineMisses() const { return deadline_misses_; }
  double period() const { return period_s_; }

 private:
  VehicleInterface& vehicle_;
  NmpcController& controller_;
  SafetySupervisor& supervisor_;
  double period_s_;
  std::optional<double> last_tick_;  ///< the last tick run() stepped at [s]
  int deadline_misses_ = 0;
};

}  // namespace kart
