#include "controller/costs/state_weights.h"

namespace kart {

StateWeightsTerm::StateWeightsTerm(const OcpWeights& w) {
  curvature_.state(kVy) = w.lateral_velocity;
  curvature_.state(kTv) = w.torque_vectoring;
}

double StateWeightsTerm::evaluate(const CostContext&, int, const StateVector& x, const InputVector*,
                                  const NodeDerivatives& out) const {
  const StateVector& weights = curvature_.state;
  if (out.gradient_x != nullptr) *out.gradient_x += weights.cwiseProduct(x);
  return 0.5 * x.dot(weights.cwiseProduct(x));
}

}  // namespace kart
