#include "controller/costs/terminal.h"

#include <cmath>

#include "controller/ocp.h"

namespace kart {

TerminalTerm::TerminalTerm(const OcpWeights& w) {
  curvature_.state(kTime) = w.terminal_time;
  curvature_.state(kEpsi) = w.terminal_heading;
  curvature_.state(kEy) = w.terminal_offset;
}

double TerminalTerm::evaluate(const CostContext& context, int, const StateVector& x,
                              const InputVector*, const NodeDerivatives& out) const {
  const auto [heading_ref, offset_ref] = context.ocp.terminalReference(context.s0);
  const double w_t = curvature_.state(kTime);
  const double w_psi = curvature_.state(kEpsi);
  const double w_y = curvature_.state(kEy);
  if (out.gradient_x != nullptr) {
    StateVector& g = *out.gradient_x;
    g(kTime) += w_t * x(kTime);
    g(kEpsi) += w_psi * (x(kEpsi) - heading_ref);
    g(kEy) += w_y * (x(kEy) - offset_ref);
  }
  return 0.5 * (w_t * x(kTime) * x(kTime) + w_psi * std::pow(x(kEpsi) - heading_ref, 2) +
                w_y * std::pow(x(kEy) - offset_ref, 2));
}

}  // namespace kart
