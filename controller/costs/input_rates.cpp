#include "controller/costs/input_rates.h"

namespace kart {

InputRatesTerm::InputRatesTerm(const OcpWeights& w) {
  curvature_.input << w.d_acc, w.d_steer, w.d_tv, w.slack;
}

double InputRatesTerm::evaluate(const CostContext&, int, const StateVector&, const InputVector* u,
                                const NodeDerivatives& out) const {
  const InputVector& weights = curvature_.input;
  if (out.gradient_u != nullptr) *out.gradient_u += weights.cwiseProduct(*u);
  return 0.5 * u->dot(weights.cwiseProduct(*u));
}

}  // namespace kart
