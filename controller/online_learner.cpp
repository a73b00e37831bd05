#include "controller/online_learner.h"

#include <stdexcept>

namespace kart {

OnlineLearner::OnlineLearner(GpIntervalModels& models, const OnlineGpSettings& settings,
                             RearGripEstimate* rear_grip, const TargetSmoothing& smoothing,
                             NominalModel* grip_prior)
    : estimator_((validateOnlineGpSettings(settings, "online GP settings"), smoothing),
                 settings.lag_steps),
      models_(models),
      rear_grip_(rear_grip),
      grip_prior_(grip_prior),
      queue_(static_cast<std::size_t>(settings.queue_length)),
      settings_(settings) {
  if (!models.learning()) throw std::invalid_argument("online learner: the models do not learn");
}

double OnlineLearner::step(const Observation& o, const Command& in_force,
                           std::chrono::steady_clock::time_point step_begin) {
  const auto begin = std::chrono::steady_clock::now();
  if (estimator_.push(o.time, o.vx, o.vy, o.yaw_rate, o.ay, in_force.acc, in_force.steer,
                      in_force.tv)) {
    const GpSample& sample = estimator_.sample();
    if (sample.input(kInputVx) >= settings_.min_speed_m_per_s) {
      if (rear_grip_ != nullptr) {
        rear_grip_->offer(sample);
        if (grip_prior_ != nullptr) grip_prior_->setRearGripShare(rear_grip_->share());
      }
      if (waiting_ == queue_.size()) {  // the oldest goes
        head_ = (head_ + 1) % queue_.size();
        --waiting_;
        ++dropped_;
      }
      queue_[(head_ + waiting_) % queue_.size()] = sample;
      ++waiting_;
    }
  }
  const auto budget = std::chrono::duration<double, std::milli>(settings_.max_step_ms);
  while (waiting_ > 0) {
    if (settings_.max_step_ms > 0.0 && std::chrono::steady_clock::now() - step_begin >= budget) {
      break;
    }
    models_.learn(queue_[head_]);
    head_ = (head_ + 1) % queue_.size();
    --waiting_;
    ++offered_;
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

}  // namespace kart
