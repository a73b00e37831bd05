#include "controller/costs/rear_grip.h"

#include <cmath>
#include <stdexcept>

#include "common/gravity.h"
#include "controller/ocp.h"
#include "models/rear_grip_estimate.h"

namespace kart {
namespace {
constexpr double kGripSmoothing2 = 1e-2;  // eps^2 of RearGrip [m^2/s^4]
}  // namespace

RearGrip::RearGrip(const KartParams& params, double use)
    : brake_share_((1.0 - params.drive.brake_front_share) * params.wheelbase() /
                   params.chassis.cog_to_front_m),
      drive_share_(params.wheelbase() / params.chassis.cog_to_front_m),
      available_(use * params.tyre_rear.d),
      transfer_(params.chassis.cog_height_m / (kGravity * params.chassis.cog_to_front_m)) {
  if (!(use > 0.0)) throw std::invalid_argument("rear grip: the use must be > 0");
}

double RearGrip::excess(const StateVector& x, double share, StateVector* gradient) const {
  const double acc = x(kAcc);
  const double axle_share = acc < 0.0 ? brake_share_ : drive_share_;
  const double ax = axle_share * acc;
  const double available = share * available_;
  const double ay = x(kVx) * x(kYawRate);
  const double demand = std::sqrt(ax * ax + ay * ay + kGripSmoothing2);
  if (gradient != nullptr) {
    gradient->setZero();
    (*gradient)(kVx) = ay * x(kYawRate) / demand;
    (*gradient)(kYawRate) = ay * x(kVx) / demand;
    (*gradient)(kAcc) = ax * axle_share / demand - available * transfer_;
  }
  return demand - available * (1.0 + transfer_ * acc);
}

RearGripTerm::RearGripTerm(const KartParams& params, double use, double weight,
                           const RearGripEstimate* estimate)
    : grip_(params, use), weight_(weight), estimate_(estimate) {}

double RearGripTerm::share() const { return estimate_ != nullptr ? estimate_->share() : 1.0; }

double RearGripTerm::residual(const CostContext& context, int j, const StateVector& x,
                              StateVector* jacobian) const {
  if (jacobian != nullptr) jacobian->setZero();
  StateVector gradient;
  const double excess = grip_.excess(x, share(), jacobian != nullptr ? &gradient : nullptr);
  if (excess <= 0.0) return 0.0;
  const double root = std::sqrt(weight_ * context.ocp.intervalLength(j));
  if (jacobian != nullptr) *jacobian = root * gradient;
  return root * excess;
}

double RearGripTerm::evaluate(const CostContext& context, int j, const StateVector& x,
                              const InputVector*, const NodeDerivatives& out) const {
  const bool derivatives = out.gradient_x != nullptr || out.curvature_xx != nullptr;
  StateVector jacobian;
  const double r = residual(context, j, x, derivatives ? &jacobian : nullptr);
  if (r > 0.0) {
    if (out.gradient_x != nullptr) *out.gradient_x += r * jacobian;
    if (out.curvature_xx != nullptr) out.curvature_xx->noalias() += jacobian * jacobian.transpose();
  }
  return 0.5 * std::pow(r, 2);
}

}  // namespace kart
