#pragma once
// The Ipopt back-end of the OCP solver interface: the full multiple-shooting NLP with its
// exact sparsity, a Gauss-Newton Hessian (the cost is least squares) or the exact one, and
// primal-dual warm starts.

#include <memory>
#include <string>

#include "common/enum_names.h"
#include "common/range.h"
#include "controller/ocp_solver.h"

namespace kart {

/// The Hessian of Ipopt's Lagrangian.
enum class IpoptHessian {
  /// The cost's Hessian, plus the curvature of each interval's time h / s_dot times its
  /// multiplier, plus a proximal term.
  kGaussNewton,
  /// Plus the multipliers times the shooting maps' second derivatives, by central
  /// differences of their analytic Jacobians: robust and dear.
  kExact,
};

template <>
struct EnumNames<IpoptHessian> {
  static constexpr std::pair<IpoptHessian, std::string_view> kValues[] = {
      {IpoptHessian::kGaussNewton, "gauss_newton"}, {IpoptHessian::kExact, "exact"}};
};

/// Ipopt's barrier-parameter update (`mu_strategy`).
enum class IpoptMuStrategy {
  kAdaptive,  ///< Ipopt's adaptive rule
  kMonotone,  ///< Fiacco-McCormick: decreased once a barrier problem is solved
};

template <>
struct EnumNames<IpoptMuStrategy> {
  static constexpr std::pair<IpoptMuStrategy, std::string_view> kValues[] = {
      {IpoptMuStrategy::kAdaptive, "adaptive"}, {IpoptMuStrategy::kMonotone, "monotone"}};
};

/// Ipopt's settings for the OCP.
struct IpoptSolverSettings {
  double tolerance = 1e-4;             ///< Ipopt `tol` (scaled; constraints have their own)
  double constraint_tolerance = 1e-7;  ///< `constr_viol_tol` (absolute, unscaled)
  /// `max_iter`: the cap of a Gauss-Newton solve, after which the exact-Hessian rescue
  /// takes over (docs/controller.md).
  int max_iterations = 30;
  /// `max_cpu_time` of a solve and its exact rescue together (CPU time in Ipopt 3.11). In
  /// simulation a guard that must not bind, or results would depend on the machine's load
  /// (deadline misses are counted); on the kart (kart_node) the deadline, below the period.
  double max_seconds = 5.0;
  /// The first attempt's Hessian; a Gauss-Newton solve that fails is resumed with the
  /// exact one (the alternatives tried: docs/controller.md).
  IpoptHessian hessian = IpoptHessian::kGaussNewton;
  /// A proximal term added to the Gauss-Newton Hessian's diagonal on every variable.
  double gauss_newton_regularisation = 1e-3;
  /// When a Gauss-Newton solve fails, solve again from its last iterate with the exact
  /// Hessian (at most rescue_max_iterations more iterations).
  bool exact_rescue = true;
  int rescue_max_iterations = 60;
  IpoptMuStrategy mu_strategy = IpoptMuStrategy::kAdaptive;  ///< `mu_strategy`
  double warm_mu_init = 1e-4;    ///< `mu_init` when warm-started (cold: Ipopt's 0.1)
  bool mehrotra = false;         ///< `mehrotra_algorithm`
  int mumps_mem_percent = 1000;  ///< `mumps_mem_percent`

  template <class Visitor>
  void visit(Visitor& v) {
    v("tolerance", tolerance, "Ipopt tol", Range::above(0, 1e3));
    v("constraint_tolerance", constraint_tolerance, "Ipopt constr_viol_tol", Range::above(0, 1e3));
    v("max_iterations", max_iterations, "iteration cap (max_iter)", Range{1, 10000});
    v("max_seconds", max_seconds, "time cap per solve [s] (max_cpu_time)", Range::above(0, 3600));
    v("hessian", hessian, "gauss_newton | exact");
    v("gauss_newton_regularisation", gauss_newton_regularisation,
      "added to the Gauss-Newton Hessian's diagonal on every variable", Range{0, 1e6});
    v("exact_rescue", exact_rescue, "retry a failed Gauss-Newton solve with the exact Hessian");
    v("rescue_max_iterations", rescue_max_iterations, "iteration cap of that retry",
      Range{1, 10000});
    v("mu_strategy", mu_strategy, "barrier update: adaptive or monotone");
    v("warm_mu_init", warm_mu_init, "initial barrier parameter of a warm start",
      Range::above(0, 1e3));
    v("mehrotra", mehrotra, "Mehrotra's predictor-corrector (mehrotra_algorithm)");
    v("mumps_mem_percent", mumps_mem_percent, "MUMPS workspace growth [%]", Range{1, 100000});
  }
};

/// Throws InputError naming `source` and the field for settings Ipopt cannot take.
void validateIpoptSolverSettings(const IpoptSolverSettings& settings, const std::string& source);

/// The OCP solved by Ipopt (MUMPS). One instance per controller; not thread-safe.
class IpoptOcpSolver final : public OcpSolver {
 public:
  explicit IpoptOcpSolver(const IpoptSolverSettings& settings = {});
  ~IpoptOcpSolver() override;

  using OcpSolver::solve;
  SolveResult solve(const Ocp& ocp, const OcpData& data, double s0, const StateVector& x0,
                    const OcpSolution* warm_start) override;
  std::string name() const override { return "ipopt"; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kart
