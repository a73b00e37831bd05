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
  out.primal = ocp.shifted(previous.primal, distance);
  out.has_duals = previous.has_duals;
  if (previous.has_duals) {
    const OcpDuals& d = previous.duals;
    out.duals.continuity = ocp.shiftedPerNode(d.continuity, distance);
    out.duals.track = ocp.shiftedPerNode(d.track, distance);
    out.duals.state_lower = ocp.shiftedPerNode(d.state_lower, distance);
    out.duals.state_upper = ocp.shiftedPerNode(d.state_upper, distance);
    out.duals.input_lower = ocp.shiftedPerNode(d.input_lower, distance);
    out.duals.input_upper = ocp.shiftedPerNode(d.input_upper, distance);
  }
  return out;
}

}  // namespace kart
