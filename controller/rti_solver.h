#pragma once
// The Real-Time Iteration SQP back-end of the OCP solver interface (Diehl et al.,
// "Real-time optimization and nonlinear model predictive control of processes governed by
// differential-algebraic equations", J. Process Control 2002): one QP per control step.
//
// Preparation (no measurement needed): shoot every interval from the initial guess (the
// last plan shifted) with sensitivities and build the QP in the absolute variables,
//   x_{j+1} = A_j x_j + B_j u_j + (F_j - A_j xbar_j - B_j ubar_j),
// with a Gauss-Newton Hessian: the cost's own (diagonal) Hessian, the curvature of each
// interval's time times the time row's multiplier w_t t_N (Ocp::timeCurvature, projected
// onto the positive semidefinite cone), and a proximal term. Bounds are the OCP's; the
// track rows e_y_j + eta_j are general rows, the terminal one e_y_N + eta_{N-1} written
// through the last interval's linearised dynamics.
// Feedback: x_0 := the measurement, solve the QP (StructuredQpSolver, Riccati interior
// point), the QP's solution is the plan. Optional further SQP iterations take an l1-merit
// line search. prepare() and feedback() allocate nothing once sized.

#include <chrono>
#include <memory>
#include <string>

#include "common/range.h"
#include "controller/ocp_solver.h"
#include "controller/structured_qp.h"

namespace kart {

/// Settings of the RTI SQP.
struct RtiSolverSettings {
  /// SQP iterations (one QP each) per solve from a warm start at most: 1 is the textbook
  /// real-time iteration; the second is skipped where the first leaves no defect
  /// (defect_tolerance). Why two: docs/controller.md.
  int iterations = 2;
  /// The same when the OCP has per-interval models (the LbNMPC's local GPs), whose
  /// neighbour sets change the model before every solve (why three: docs/controller.md).
  int interval_model_iterations = 3;
  /// SQP iterations per solve without a warm start (the first of a run), with line search.
  int cold_iterations = 30;
  /// Of a prepared solve's iterations (OcpSolver::solvePrepared), the QPs solved after the
  /// measurement; the command is the last one's. The rest, up to the warm cap, run after the
  /// command is sent (refinePrepared) and improve the next step's warm start. The second QP
  /// is skipped where the first leaves no defect (defect_tolerance,
  /// interval_model_defect_tolerance). Why two, with either model: docs/controller.md, "Two
  /// phases".
  int feedback_qps = 2;
  int interval_model_feedback_qps = 2;  ///< the same with per-interval models (the local GPs)
  /// Extra iterations stop when the step's largest component is below this.
  double step_tolerance = 1e-6;
  /// > 0: a warm solve's second QP is skipped when the first QP's solution has no shooting
  /// defect above this (the linearisation held over the step; the test is one shooting
  /// pass without sensitivities); 0: never skipped (the choice: docs/controller.md).
  double defect_tolerance = 5e-3;
  /// The same with per-interval models; off, as their shooting makes the test dear.
  double interval_model_defect_tolerance = 0.0;
  /// Added to the Gauss-Newton Hessian's diagonal on every variable (as Ipopt's).
  double regularisation = 1e-3;
  /// When a solve fails (a QP infeasible or not convex: the iterate has gone where the
  /// linearisation has no answer), solve again with the rescue solver given at
  /// construction, from the same warm start. Not real time, but rare; counted in
  /// SolveResult::rescued. A QP at its iteration cap is no failure: its iterate is
  /// feasible to sqrt(qp_tolerance), and the solve says kIterationLimit.
  bool rescue = true;
  int qp_max_iterations = 50;  ///< interior-point iterations per QP at most
  double qp_tolerance = 1e-8;  ///< the QP's residual and complementarity tolerance
  /// Whether each QP's interior point is polished to its active set's exact solution
  /// (StructuredQpSettings::polish_penalty).
  bool qp_polish = false;

  template <class Visitor>
  void visit(Visitor& v) {
    v("iterations", iterations, "SQP iterations per warm-started solve (1: RTI)", Range{1, 100});
    v("interval_model_iterations", interval_model_iterations,
      "the same with per-interval models (the local GPs)", Range{1, 100});
    v("cold_iterations", cold_iterations, "SQP iterations of a cold solve (line search)",
      Range{1, 1000});
    v("feedback_qps", feedback_qps,
      "QPs of a prepared solve after the measurement (the rest after the command)", Range{1, 100});
    v("interval_model_feedback_qps", interval_model_feedback_qps,
      "the same with per-interval models (the local GPs)", Range{1, 100});
    v("step_tolerance", step_tolerance, "extra iterations stop below this step [inf norm]",
      Range{0, 1e3});
    v("defect_tolerance", defect_tolerance,
      "> 0: skip a warm solve's second QP if its first leaves no defect above this", Range{0, 1e3});
    v("interval_model_defect_tolerance", interval_model_defect_tolerance,
      "the same with per-interval models (the local GPs)", Range{0, 1e3});
    v("regularisation", regularisation, "proximal term on the Gauss-Newton Hessian", Range{0, 1e6});
    v("rescue", rescue, "a failed solve is solved again by the rescue solver (Ipopt)");
    v("qp_max_iterations", qp_max_iterations, "interior-point iterations per QP at most",
      Range{1, 1000});
    v("qp_tolerance", qp_tolerance, "QP residual / complementarity tolerance", Range::above(0, 1));
    v("qp_polish", qp_polish, "polish each QP's interior point to its active set's solution");
  }
};

/// Throws InputError naming `source` and the field for settings that make no solver.
void validateRtiSolverSettings(const RtiSolverSettings& settings, const std::string& source);

/// The OCP's QP shape: 9 states, 4 inputs, 2 general rows (the track rows).
using OcpQpSolver = StructuredQpSolver<kStateSize, kInputSize, 2>;

/// The RTI SQP. One instance per controller; not thread-safe.
class RtiOcpSolver final : public OcpSolver {
 public:
  /// With `rescue` (e.g. Ipopt; used only if settings.rescue) failed solves are solved again.
  explicit RtiOcpSolver(const RtiSolverSettings& settings = {},
                        std::unique_ptr<OcpSolver> rescue = nullptr);
  ~RtiOcpSolver() override;

  using OcpSolver::solve;
  /// Preparation, then feedback, then (if set) more SQP iterations.
  SolveResult solve(const Ocp& ocp, const OcpData& data, double s0, const StateVector& x0,
                    const OcpSolution* warm_start) override;
  std::string name() const override { return "rti"; }
  /// The linearisation around warm_start (prepare()), before the measurement.
  bool prepareSolve(const Ocp& ocp, const OcpData& data, double s0,
                    const OcpSolution& warm_start) override;
  /// The feedback of the solve prepareSolve() prepared: its first QP (a whole solve() if
  /// it prepared another problem or failed). The further SQP iterations wait for
  /// refinePrepared().
  const SolveResult& solvePrepared(const Ocp& ocp, const OcpData& data, double s0,
                                   const StateVector& x0, const OcpSolution& warm_start) override;
  /// The further SQP iterations (up to the warm cap) of the last solvePrepared().
  int refinePrepared(const Ocp& ocp, const OcpData& data, double s0,
                     OcpSolution& solution) override;
  /// Sizes the workspace and the QP for `ocp`'s interval count (solve() would, the first
  /// time, inside its own timing).
  void reserve(const Ocp& ocp) override;

  /// The preparation phase: linearises `ocp` with `data` for a horizon from s0 around
  /// `guess` (same node count) and builds the QP. False if the shooting was not finite.
  /// `ocp` and `data` must outlive the following feedback().
  bool prepare(const Ocp& ocp, const OcpData& data, double s0, const OcpTrajectory& guess);
  /// The feedback phase: the prepared QP solved from x_0 = x0. The result lives until the
  /// next prepare().
  const SolveResult& feedback(const StateVector& x0);

  /// The last prepared QP (for tests: the same QP handed to an independent solver).
  OcpQpSolver& qp();
  const RtiSolverSettings& settings() const;

 private:
  /// The feedback and the further iterations, `cap` QPs in all (0: the settings' cap), of
  /// a prepared solve begun at `begin`.
  const SolveResult& iterate(const Ocp& ocp, const OcpData& data, double s0, const StateVector& x0,
                             const OcpSolution* warm_start,
                             std::chrono::steady_clock::time_point begin, int cap);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kart
