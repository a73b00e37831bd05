#include "controller/ocp_solver.h"

namespace kart {

std::string_view toString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kSolved:
      return "solved";
    case SolveStatus::kIterationLimit:
      return "iteration_limit";
    case SolveStatus::kTimeLimit:
      return "time_limit";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

OcpSolution shiftedSolution(const Ocp& ocp, const OcpSolution& previous, double distance) {
  OcpSolution out;
  shiftSolution(ocp, previous, distance, out);
  return out;
}

void shiftSolution(const Ocp& ocp, const OcpSolution& previous, double distance, OcpSolution& out) {
  ocp.shift(previous.primal, distance, out.primal);
  out.has_duals = previous.has_duals;
  if (previous.has_duals) {
    const OcpDuals& d = previous.duals;
    ocp.shiftPerNode(d.continuity, distance, out.duals.continuity);
    ocp.shiftPerNode(d.track, distance, out.duals.track);
    ocp.shiftPerNode(d.state_lower, distance, out.duals.state_lower);
    ocp.shiftPerNode(d.state_upper, distance, out.duals.state_upper);
    ocp.shiftPerNode(d.input_lower, distance, out.duals.input_lower);
    ocp.shiftPerNode(d.input_upper, distance, out.duals.input_upper);
  }
}

}  // namespace kart
