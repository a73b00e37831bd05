#pragma once
// The solver interface of the NMPC: solve(problem, x0, warm start) -> result. Ipopt (the
// reference) and the RTI SQP implement it; the NMPC loop knows only this.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "controller/ocp.h"

namespace kart {

/// How a solve ended. Anything but kSolved means the NMPC must not trust the result.
enum class SolveStatus : std::uint8_t {
  kSolved,          ///< converged to the tolerance
  kIterationLimit,  ///< stopped at the iteration cap
  kTimeLimit,       ///< stopped at the time cap
  kInfeasible,      ///< the solver found the problem (locally) infeasible
  kFailed,          ///< anything else: a numerical failure, NaN, a solver error
};

/// The status as a word for logs ("solved", "iteration_limit", ...).
std::string_view toString(SolveStatus status);

/// The multipliers of a solution, node by node (see the layout in ocp.h).
struct OcpDuals {
  std::vector<StateVector> continuity;                ///< N: of F(x_j, u_j) - x_{j+1} = 0
  std::vector<double> track;                          ///< N + 1: of e_y_j + eta = bounded
  std::vector<StateVector> state_lower, state_upper;  ///< N + 1: of the state bounds (>= 0)
  std::vector<InputVector> input_lower, input_upper;  ///< N: of the input bounds (>= 0)
};

/// A primal (and, if the solver gives them, dual) solution.
struct OcpSolution {
  OcpTrajectory primal;
  OcpDuals duals;
  bool has_duals = false;
};

/// What a solve returns.
struct SolveResult {
  SolveStatus status = SolveStatus::kFailed;
  OcpSolution solution;
  int iterations = 0;
  double solve_seconds = 0.0;  ///< wall time of the solve
  double cost = 0.0;
  bool rescued = false;  ///< a first attempt failed and a more robust second one made this
  /// Largest violation of any constraint (dynamics, track, bounds) at the returned point;
  /// RTI: of the linearised constraints its last QP solved (the nonlinear defects of the
  /// returned point are known at the next linearisation).
  double constraint_violation = 0.0;
  int qp_iterations = 0;  ///< RTI: interior-point iterations of its QPs
  /// RTI: the feedback phase alone (measurement to plan); the rest of solve_seconds is
  /// preparation (linearisation) that needs no measurement.
  double feedback_seconds = 0.0;
};

/// A solver of the OCP for a horizon starting at arc length `s0` from the fixed state `x0`.
/// Every call takes the problem (`ocp`) and the data of the solve at hand (`data`, made by
/// ocp.createData() and prepared by its owner); the solver only reads them.
class OcpSolver {
 public:
  virtual ~OcpSolver() = default;
  /// Solves from `warm_start` if given (same node count as `ocp`), else from a cold start.
  virtual SolveResult solve(const Ocp& ocp, const OcpData& data, double s0, const StateVector& x0,
                            const OcpSolution* warm_start) = 0;
  /// The same with data of its own, made for this solve and unprepared (steps of at most
  /// rk4_step_m; an OCP whose intervals have their own models needs prepared data, the form
  /// above). Allocates: for one-off solves, not a control loop.
  SolveResult solve(const Ocp& ocp, double s0, const StateVector& x0,
                    const OcpSolution* warm_start) {
    const OcpData data = ocp.createData();
    return solve(ocp, data, s0, x0, warm_start);
  }
  /// Sizes the solver's memory for `ocp`'s horizon before the control loop, so that the
  /// first solve pays no allocation or first touch of it (the RTI's workspace and QP; a
  /// solver that allocates per solve, as Ipopt, does nothing).
  virtual void reserve(const Ocp& ocp) { static_cast<void>(ocp); }
  /// "ipopt", "rti", ...
  virtual std::string name() const = 0;

  /// The preparation phase of a two-phase solver (before the measurement): prepares the
  /// solve of `ocp` with `data` (prepared around warm_start.primal) for a horizon from `s0`
  /// from `warm_start`; `data` and `warm_start` must outlive the solvePrepared() that
  /// follows. Returns whether it did; a one-phase solver (the default) does nothing and
  /// returns false.
  virtual bool prepareSolve(const Ocp& ocp, const OcpData& data, double s0,
                            const OcpSolution& warm_start) {
    static_cast<void>(ocp), static_cast<void>(data), static_cast<void>(s0);
    static_cast<void>(warm_start);
    return false;
  }
  /// The feedback phase: the solve prepareSolve() prepared, from the measured `x0`, as
  /// solve(ocp, data, s0, x0, &warm_start) with the same arguments would give it, its
  /// solve_seconds the feedback phase's alone (the preparation is its caller's to count).
  /// A one-phase solver solves it whole.
  /// The result is the solver's, valid until its next call.
  virtual const SolveResult& solvePrepared(const Ocp& ocp, const OcpData& data, double s0,
                                           const StateVector& x0, const OcpSolution& warm_start) {
    whole_ = solve(ocp, data, s0, x0, &warm_start);
    return whole_;
  }
  /// After the command of solvePrepared()'s plan is out: the solver's further iterations on
  /// the same problem (same ocp, data and s0), their plan into `solution` (the next warm
  /// start) if they ended solved. Returns how many ran; a solver whose feedback is the
  /// whole solve (the default) has none.
  virtual int refinePrepared(const Ocp& ocp, const OcpData& data, double s0,
                             OcpSolution& solution) {
    static_cast<void>(ocp), static_cast<void>(data), static_cast<void>(s0);
    static_cast<void>(solution);
    return 0;
  }

 private:
  SolveResult whole_;  ///< the default solvePrepared()'s result
};

/// A solution moved on by `distance` [m] (primal and duals), for the next warm start.
OcpSolution shiftedSolution(const Ocp& ocp, const OcpSolution& previous, double distance);
/// The same into `out` (not `previous`), which allocates nothing once it has the sizes.
void shiftSolution(const Ocp& ocp, const OcpSolution& previous, double distance, OcpSolution& out);

}  // namespace kart
