#pragma once
// The LbNMPC's learning in the loop: every control period's measurement, with the commands
// in force, goes through the causal target pipeline (models/causal_targets.h), and each
// sample it makes is offered to the GP interval models' dictionaries, once the period's
// command is known (the next solve plans with it).

#include <chrono>
#include <vector>

#include "controller/gp_interval_models.h"
#include "controller/vehicle_interface.h"
#include "models/causal_targets.h"
#include "models/dataset.h"
#include "models/nominal_model.h"
#include "models/rear_grip_estimate.h"

namespace kart {

/// Online learning of one controller. Allocates nothing after construction. Not
/// thread-safe.
class OnlineLearner {
 public:
  /// Learns into `models` (which must learn(), and outlive this) with `settings` (those of
  /// the models' GP settings) and the target pipeline `smoothing`; offers every sample it
  /// makes to `rear_grip` too, if given, and then gives its share to `grip_prior`, if given
  /// (the models' prior; both must outlive this).
  OnlineLearner(GpIntervalModels& models, const OnlineGpSettings& settings,
                RearGripEstimate* rear_grip = nullptr, const TargetSmoothing& smoothing = {},
                NominalModel* grip_prior = nullptr);

  /// One control period: `observation` and the commands `in_force` at it. Offers the samples
  /// waiting while the step begun at `step_begin` has used less than settings.max_step_ms
  /// (if set). Returns the seconds it took.
  double step(const Observation& observation, const Command& in_force,
              std::chrono::steady_clock::time_point step_begin);

  long samplesOffered() const { return offered_; }
  long samplesDropped() const { return dropped_; }  ///< the queue was full
  const OnlineGpSettings& settings() const { return settings_; }

 private:
  CausalTargetEstimator estimator_;
  GpIntervalModels& models_;
  RearGripEstimate* rear_grip_;
  NominalModel* grip_prior_;
  std::vector<GpSample> queue_;  ///< a ring of queue_length
  std::size_t head_ = 0, waiting_ = 0;
  long offered_ = 0, dropped_ = 0;
  OnlineGpSettings settings_;
};

}  // namespace kart
