#pragma once
// Weighted squares of states at every stage node, not in the paper: the lateral velocity
// (keeps plans out of slides the nominal model believes in and the plant does not survive)
// and the torque vectoring (a direction the cost barely sees otherwise); docs/controller.md.

#include "controller/cost_term.h"
#include "controller/ocp_settings.h"

namespace kart {

/// 1/2 (w_vy vy^2 + w_tv tv^2) at j = 0..N-1.
class StateWeightsTerm final : public DiagonalCostTerm {
 public:
  explicit StateWeightsTerm(const OcpWeights& weights);
  std::string_view name() const override { return "state weights"; }
  CostNodes nodes() const override { return CostNodes::kStages; }
  double evaluate(const CostContext& context, int j, const StateVector& x, const InputVector* u,
                  const NodeDerivatives& out) const override;
};

}  // namespace kart
