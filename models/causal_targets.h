#pragma once
// The sensor pipeline of models/dataset.h run causally, for a model that learns while the kart
// drives: the same smoothers of vy (with the IMU's ay - r vx as its rate) and of the yaw
// rate, each a fixed-lag smoother, so that the GP sample of control period k (its input and
// the targets dvy/dt, d yaw_rate/dt) is known `lag` periods later.

#include <cstddef>
#include <vector>

#include "models/acceleration_model.h"
#include "models/dataset.h"
#include "models/rts_smoother.h"

namespace kart {

/// One sample of the GP's data: the model input and the two outputs' targets.
struct GpSample {
  double time = 0.0;          ///< when it was measured [s]
  AccelerationInput input;    ///< vx, vy, yaw rate as estimated, the commands in force
  AccelerationOutput target;  ///< [dvy/dt [m/s^2], d yaw_rate/dt [rad/s^2]] as estimated
};

/// The causal target pipeline. Allocates nothing after construction.
class CausalTargetEstimator {
 public:
  /// Throws std::invalid_argument for lag < 0 or bad smoother settings.
  CausalTargetEstimator(const TargetSmoothing& smoothing, int lag);

  /// One control period's measurement at time `t` [s]: vx, vy [m/s], yaw rate [rad/s], the
  /// IMU's ay [m/s^2], and the commands in force (acc_cmd [m/s^2], steer [rad], tv [m/s^2]).
  /// Returns whether the sample of `lag` periods before is ready in sample(). A measurement
  /// at the last one's time is ignored (a real kart's loop may see one twice); one that is
  /// not finite, or earlier than the last, starts a new stretch (the smoothers forget).
  /// Never throws.
  bool push(double t, double vx, double vy, double yaw_rate, double ay, double acc_cmd,
            double steer, double tv);
  /// The sample the last push() made ready.
  const GpSample& sample() const { return sample_; }
  /// Forgets every measurement.
  void reset();
  int lag() const { return vy_.lag(); }

 private:
  struct Inputs {
    double vx = 0.0, acc_cmd = 0.0, steer = 0.0, tv = 0.0;
  };
  FixedLagSmoother vy_, yaw_rate_;
  std::vector<Inputs> inputs_;  ///< a ring of the last lag + 1 periods' vx and commands
  std::size_t count_ = 0;
  double last_time_ = 0.0;  ///< of the last measurement pushed
  GpSample sample_;
};

}  // namespace kart
