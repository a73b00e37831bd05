#include "models/causal_targets.h"

#include <cmath>

namespace kart {

CausalTargetEstimator::CausalTargetEstimator(const TargetSmoothing& smoothing, int lag)
    : vy_(smoothing.vy_smoother, lag),
      yaw_rate_(smoothing.yaw_rate_smoother, lag),
      inputs_(static_cast<std::size_t>(lag) + 1) {}

void CausalTargetEstimator::reset() {
  vy_.reset();
  yaw_rate_.reset();
  count_ = 0;
}

bool CausalTargetEstimator::push(double t, double vx, double vy, double yaw_rate, double ay,
                                 double acc_cmd, double steer, double tv) {
  for (const double v : {t, vx, vy, yaw_rate, ay, acc_cmd, steer, tv}) {
    if (!std::isfinite(v)) {
      reset();
      return false;
    }
  }
  if (count_ > 0 && t == last_time_) return false;  // the same measurement again
  if (count_ > 0 && t < last_time_) reset();        // the clock went back: a new stretch
  last_time_ = t;
  vy_.push(t, vy, lateralRate(ay, yaw_rate, vx));
  yaw_rate_.push(t, yaw_rate);
  inputs_[count_ % inputs_.size()] = {vx, acc_cmd, steer, tv};
  ++count_;
  if (!vy_.ready()) return false;
  const Inputs& then = inputs_[count_ % inputs_.size()];  // the oldest in the ring
  const FixedLagSmoother::Estimate lateral = vy_.estimate();
  const FixedLagSmoother::Estimate yaw = yaw_rate_.estimate();
  sample_.time = lateral.time;
  sample_.input << then.vx, lateral.value, yaw.value, then.acc_cmd, then.steer, then.tv;
  sample_.target << lateral.rate, yaw.rate;
  return true;
}

}  // namespace kart
