#include "models/rear_grip_estimate.h"

#include <algorithm>
#include <cmath>

#include "common/config.h"

namespace kart {

RearGripEstimate::RearGripEstimate(const KartParams& params,
                                   const RearGripEstimateSettings& settings,
                                   const std::string& source)
    : nominal_(params), settings_((checkRanges(settings, source), settings)) {
  if (settings_.memory > 0) {
    forgetting_ = 1.0 - 1.0 / settings_.memory;
    const double force = std::max(settings_.min_force_mps2, 1.0);
    const double prior = settings_.memory * force * force;
    cross_ = prior;
    nominal_squared_ = prior;
  }
}

double RearGripEstimate::measuredRearForce(const GpSample& sample) const {
  const ChassisParams& c = nominal_.params().chassis;
  const double lateral_acceleration =
      sample.target(0) + sample.input(kInputVx) * sample.input(kInputYawRate);
  return (c.cog_to_front_m * lateral_acceleration -
          c.yaw_inertia_kgm2 / c.mass_kg * sample.target(1) +
          c.half_track_rear_m * 0.5 * sample.input(kInputTv)) /
         nominal_.params().wheelbase();
}

void RearGripEstimate::offer(const GpSample& sample) {
  if (settings_.memory == 0 || !sample.target.allFinite() || !sample.input.allFinite()) return;
  const double nominal = nominal_.rearLateralAcceleration(sample.input);
  if (std::abs(nominal) < settings_.min_force_mps2) return;
  const double measured = measuredRearForce(sample);
  cross_ = forgetting_ * cross_ + measured * nominal;
  nominal_squared_ = forgetting_ * nominal_squared_ + nominal * nominal;
  ratio_ = cross_ / nominal_squared_;
  share_ = std::clamp(ratio_ / (1.0 - settings_.tolerance), settings_.min_share, 1.0);
  ++counted_;
}

}  // namespace kart
