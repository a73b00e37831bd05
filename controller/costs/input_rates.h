#pragma once
// The paper's stage cost: 1/2 |[d acc, d steer, d tv, eta]|^2_W at every stage node, the
// command rates and the track constraint's slack (docs/method.md, step 6).

#include "controller/cost_term.h"
#include "controller/ocp_settings.h"

namespace kart {

/// 1/2 u' diag(w) u at j = 0..N-1, w the weights d_acc, d_steer, d_tv, slack.
class InputRatesTerm final : public DiagonalCostTerm {
 public:
  explicit InputRatesTerm(const OcpWeights& weights);
  std::string_view name() const override { return "input rates"; }
  CostNodes nodes() const override { return CostNodes::kStages; }
  double evaluate(const CostContext& context, int j, const StateVector& x, const InputVector* u,
                  const NodeDerivatives& out) const override;
};

}  // namespace kart
