#pragma once
// The paper's terminal cost: 1/2 |[t, e_psi - e_psi_ref, e_y - e_y_ref]|^2_WN at the
// horizon's end, the time it took and the reference line's heading and offset there.

#include "controller/cost_term.h"
#include "controller/ocp_settings.h"

namespace kart {

/// 1/2 (w_t t^2 + w_psi (e_psi - e_psi_ref)^2 + w_y (e_y - e_y_ref)^2) at j = N, the
/// references the line's at the end of the horizon (Ocp::terminalReference).
class TerminalTerm final : public DiagonalCostTerm {
 public:
  explicit TerminalTerm(const OcpWeights& weights);
  std::string_view name() const override { return "terminal"; }
  CostNodes nodes() const override { return CostNodes::kTerminal; }
  double evaluate(const CostContext& context, int j, const StateVector& x, const InputVector* u,
                  const NodeDerivatives& out) const override;
};

}  // namespace kart
