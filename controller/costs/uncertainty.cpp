#include "controller/costs/uncertainty.h"

#include <cmath>
#include <stdexcept>

#include "controller/ocp.h"

namespace kart {

void validateUncertaintyPenalty(const UncertaintyPenalty& penalty) {
  if (!(penalty.weight >= 0.0) || !(penalty.scale.array() > 0.0).all() ||
      !penalty.limit.allFinite()) {
    throw std::invalid_argument("OCP: the uncertainty penalty needs weight >= 0 and scales > 0");
  }
}

UncertaintyTerm::UncertaintyTerm(const UncertaintyPenalty& penalty) : penalty_(penalty) {
  validateUncertaintyPenalty(penalty_);
}

Eigen::Vector2d UncertaintyTerm::residual(const CostContext& context, int j, const StateVector& x,
                                          Jacobian* jacobian) const {
  if (jacobian != nullptr) jacobian->setZero();
  const AccelerationModel& model = context.ocp.intervalModel(context.data, j);
  const AccelerationInput input = accelerationInputOf(x);
  // Within its bound a node costs nothing: the stds (and gradients) only above it.
  AccelerationJacobian d_std;
  const AccelerationOutput std =
      model.standardDeviationAbove(input, penalty_.limit, jacobian != nullptr ? &d_std : nullptr);
  const double root = std::sqrt(penalty_.weight * context.ocp.intervalLength(j));
  Eigen::Vector2d r;
  for (int i = 0; i < 2; ++i) {
    const double excess = std(i) - penalty_.limit(i);
    r(i) = excess > 0.0 ? root * excess / penalty_.scale(i) : 0.0;
    if (jacobian == nullptr || excess <= 0.0) continue;
    // The model input is the state's [vx, vy, yaw_rate, acc_cmd, steer, tv].
    for (int k = 0; k < 6; ++k) {
      (*jacobian)(i, kAccelerationInputStates[k]) = root * d_std(i, k) / penalty_.scale(i);
    }
  }
  return r;
}

double UncertaintyTerm::evaluate(const CostContext& context, int j, const StateVector& x,
                                 const InputVector*, const NodeDerivatives& out) const {
  const bool derivatives = out.gradient_x != nullptr || out.curvature_xx != nullptr;
  Jacobian jacobian;
  const Eigen::Vector2d r = residual(context, j, x, derivatives ? &jacobian : nullptr);
  if (out.gradient_x != nullptr) out.gradient_x->noalias() += jacobian.transpose() * r;
  if (out.curvature_xx != nullptr) out.curvature_xx->noalias() += jacobian.transpose() * jacobian;
  return 0.5 * r.squaredNorm();
}

}  // namespace kart
