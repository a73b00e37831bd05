#pragma once
// Faults injected on purpose, to show that the safety supervisor acts on them: windows of
// time in which the simulator's node withholds or corrupts its messages, and in which
// kart_node's OCP solver fails (docs/hardware.md). Off unless a config sets a window.

#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "controller/ocp_solver.h"

namespace kart {

/// A window of time [start_s, start_s + duration_s); never with start_s < 0.
struct FaultWindow {
  double start_s = -1.0;    ///< when it begins [s], on the clock its user names; < 0: never
  double duration_s = 0.0;  ///< [s]

  bool active(double t) const { return start_s >= 0.0 && t >= start_s && t < start_s + duration_s; }

  template <class Visitor>
  void visit(Visitor& v) {
    v("start_s", start_s, "when it begins [s]; < 0: never");
    v("duration_s", duration_s, "how long [s]");
  }
};

/// An OCP solver that fails (status kFailed, no solution) while `failing()` says so, and
/// is `inner` otherwise.
class FaultInjectingSolver final : public OcpSolver {
 public:
  FaultInjectingSolver(std::unique_ptr<OcpSolver> inner, std::function<bool()> failing)
      : inner_(std::move(inner)), failing_(std::move(failing)) {}

  using OcpSolver::solve;
  SolveResult solve(const Ocp& ocp, const OcpData& data, double s0, const StateVector& x0,
                    const OcpSolution* warm_start) override {
    if (failing_()) return SolveResult{};
    return inner_->solve(ocp, data, s0, x0, warm_start);
  }
  std::string name() const override { return inner_->name(); }
  void reserve(const Ocp& ocp) override { inner_->reserve(ocp); }
  bool prepareSolve(const Ocp& ocp, const OcpData& data, double s0,
                    const OcpSolution& warm_start) override {
    return inner_->prepareSolve(ocp, data, s0, warm_start);
  }
  const SolveResult& solvePrepared(const Ocp& ocp, const OcpData& data, double s0,
                                   const StateVector& x0, const OcpSolution& warm_start) override {
    if (!failing_()) return inner_->solvePrepared(ocp, data, s0, x0, warm_start);
    failed_ = SolveResult{};
    return failed_;
  }
  int refinePrepared(const Ocp& ocp, const OcpData& data, double s0,
                     OcpSolution& solution) override {
    return inner_->refinePrepared(ocp, data, s0, solution);
  }

 private:
  std::unique_ptr<OcpSolver> inner_;
  std::function<bool()> failing_;
  SolveResult failed_;  ///< solvePrepared()'s result while failing
};

}  // namespace kart
