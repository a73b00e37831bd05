#pragma once
// An interior-point solver for OCP-structured QPs:
//
//   min  sum_k 1/2 [x_k; u_k]' [Q_k S_k'; S_k R_k] [x_k; u_k] + q_k' x_k + r_k' u_k
//        + 1/2 x_N' Q_N x_N + q_N' x_N
//   s.t. x_{k+1} = A_k x_k + B_k u_k + b_k,   x_0 = x0,
//        x_lb <= x_k <= x_ub (k = 1..N),   u_lb <= u_k <= u_ub (k = 0..N-1),
//        g_lb_k <= C_k x_k + D_k u_k <= g_ub_k (k = 0..N-1),  g_lb_N <= C_N x_N <= g_ub_N,
//
// with Ng general rows per stage (rows with both bounds beyond +-1e19 are absent). Soft
// constraints are slack inputs with their own cost and bounds, as the OCP's eta.
//
// Primal-dual, infeasible start, Mehrotra predictor-corrector. Each bound i of a quantity
// z (a variable or a general row) has a slack t_i = z - lb (or ub - z) > 0 and a
// multiplier lambda_i > 0; eliminating them leaves, per Newton step, an
// equality-constrained LQ problem whose Hessian has lambda / t added (on the diagonal for
// box bounds, as C' W C for general rows), solved by the Riccati recursion
// (controller/riccati.h). At convergence a polish re-solves the active set exactly (active
// constraints pinned by a penalty), since an interior point is only sqrt(mu)-accurate along
// weakly active constraints. All memory is sized at construction; solve() allocates nothing.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "controller/riccati.h"

namespace kart {

/// How a structured QP solve ended.
enum class QpStatus {
  kSolved,          ///< every residual and the complementarity below the tolerance
  kIterationLimit,  ///< out of iterations with a (nearly) feasible iterate
  kInfeasible,      ///< bounds that cross, or out of iterations with the constraints violated
  kNonConvex,       ///< a Newton step's reduced Hessian is not positive definite
  kFailed,          ///< the iterate is no longer finite
};

/// Settings of the interior-point iterations.
struct StructuredQpSettings {
  int max_iterations = 50;  ///< interior-point iterations at most
  double tolerance = 1e-9;  ///< on every residual (inf norm) and the mean complementarity
  double fraction_to_boundary = 0.995;
  /// The start: each bound's slack its distance from the start point, but at least this,
  /// and its multiplier initial_complementarity / slack (the choice: docs/controller.md).
  double initial_slack_floor = 0.1;
  double initial_complementarity = 0.1;  ///< see initial_slack_floor
  /// After convergence, re-solve with the active constraints pinned by this quadratic
  /// penalty and the others dropped (0: no polish). An interior point is only
  /// sqrt(mu)-accurate along weakly active constraints; the polish gives the active set's
  /// solution. A larger penalty costs precision in the recursion (1e8 left errors of 1e-6
  /// on the OCP's QPs, 1e6 with refinements 1e-8).
  double polish_penalty = 1e6;
  /// Active-set corrections of the polish at most (each one LQ solve).
  int polish_rounds = 4;
  /// Augmented-Lagrangian refinements after them (each one LQ solve): each shrinks the
  /// penalty's error multiplier / penalty by about the ratio of curvature to penalty.
  int polish_refinements = 1;
};

/// Ng general rows lb <= C x_k + D u_k <= ub of one stage (D unused at the terminal node).
template <int Nx, int Nu, int Ng>
struct GeneralConstraints {
  Eigen::Matrix<double, Ng, Nx> c = Eigen::Matrix<double, Ng, Nx>::Zero();
  Eigen::Matrix<double, Ng, Nu> d = Eigen::Matrix<double, Ng, Nu>::Zero();
  Eigen::Matrix<double, Ng, 1> lower = Eigen::Matrix<double, Ng, 1>::Constant(-1e20);
  Eigen::Matrix<double, Ng, 1> upper = Eigen::Matrix<double, Ng, 1>::Constant(1e20);
};

/// The solver of one QP shape (nx states, nu inputs, ng general rows per stage, N stages).
/// Not thread-safe.
template <int Nx, int Nu, int Ng = 1>
class StructuredQpSolver {
 public:
  using StateVector = Eigen::Matrix<double, Nx, 1>;
  using InputVector = Eigen::Matrix<double, Nu, 1>;
  using RowVector = Eigen::Matrix<double, Ng, 1>;
  using Constraints = GeneralConstraints<Nx, Nu, Ng>;
  static constexpr double kInfinity = 1e19;

  /// A QP of `stages` stages; its terms are those of an LQ problem (qp()) plus the bounds.
  explicit StructuredQpSolver(int stages, StructuredQpSettings settings = {})
      : settings_(settings),
        qp_(stages),
        newton_(stages),
        x_(stages + 1, StateVector::Zero()),
        u_(stages, InputVector::Zero()),
        nu_(stages + 1, StateVector::Zero()),
        x_bounds_(stages + 1),
        u_bounds_(stages),
        general_(stages + 1),
        g_bounds_(stages + 1),
        g_(stages + 1, RowVector::Zero()),
        iterate_q_x_(stages, StateVector::Zero()),
        iterate_r_u_(stages, InputVector::Zero()) {
    x_lb_.setConstant(-kInfinity);
    x_ub_.setConstant(kInfinity);
    u_lb_.setConstant(-kInfinity);
    u_ub_.setConstant(kInfinity);
  }

  int stages() const { return qp_.stages(); }
  /// The QP's cost and dynamics, in the Riccati solver's terms.
  RiccatiSolver<Nx, Nu>& qp() { return qp_; }
  /// Bounds on every x_k, k >= 1, and on every u_k.
  void setStateBounds(const StateVector& lower, const StateVector& upper) {
    x_lb_ = lower;
    x_ub_ = upper;
  }
  void setInputBounds(const InputVector& lower, const InputVector& upper) {
    u_lb_ = lower;
    u_ub_ = upper;
  }
  /// The primal point the next solve starts from (by default the last solution): x_k for
  /// k >= 1 and u_k.
  void setStartState(int k, const StateVector& x) { x_[static_cast<std::size_t>(k)] = x; }
  void setStartInput(int k, const InputVector& u) { u_[static_cast<std::size_t>(k)] = u; }
  /// Stage k's general rows (k = 0..N; at k = N only C is used). All absent by default.
  Constraints& constraints(int k) { return general_[static_cast<std::size_t>(k)]; }
  const Constraints& constraints(int k) const { return general_[static_cast<std::size_t>(k)]; }

  /// Solves from x_0 = x0. Returns the status; the iterate is the solution if kSolved.
  QpStatus solve(const StateVector& x0) {
    const int n = stages();
    polished_ = false;
    iterations_ = 0;
    if (!initialise(x0)) return QpStatus::kInfeasible;
    for (; iterations_ < settings_.max_iterations; ++iterations_) {
      const double mu = meanComplementarity();
      const double residual = residualNorm();
      if (!std::isfinite(residual) || !std::isfinite(mu)) return QpStatus::kFailed;
      if (residual <= settings_.tolerance && mu <= settings_.tolerance) {
        if (settings_.polish_penalty > 0.0) polished_ = polish();
        return QpStatus::kSolved;
      }
      // Predictor (affine scaling): the Newton step for t lambda = 0.
      if (!newtonStep(0.0, false)) return nearlyDone(mu);
      const double alpha_affine = stepLength(1.0);
      const double mu_affine = complementarityAfter(alpha_affine);
      const double sigma = std::pow(std::clamp(mu_affine / std::max(mu, 1e-300), 0.0, 1.0), 3);
      // Corrector: centring sigma mu and the predictor's second-order term.
      if (!newtonStep(sigma * mu, true)) return nearlyDone(mu);
      const double alpha = stepLength(settings_.fraction_to_boundary);
      for (int k = 0; k <= n; ++k) {
        if (k > 0) x_[k] += alpha * newton_.x(k);
        nu_[k] = (1.0 - alpha) * nu_[k] + alpha * newton_.lambda(k);
        x_bounds_[k].step(alpha);
        g_bounds_[k].step(alpha);
        if (k < n) {
          u_[k] += alpha * newton_.u(k);
          u_bounds_[k].step(alpha);
        }
      }
    }
    if (residualNorm() <= settings_.tolerance && meanComplementarity() <= settings_.tolerance) {
      return QpStatus::kSolved;
    }
    // Out of iterations: still infeasible means (most likely) no feasible point exists.
    return primal_residual_ > std::sqrt(settings_.tolerance) ? QpStatus::kInfeasible
                                                             : QpStatus::kIterationLimit;
  }

  const StateVector& x(int k) const { return x_[static_cast<std::size_t>(k)]; }
  const InputVector& u(int k) const { return u_[static_cast<std::size_t>(k)]; }
  /// The multiplier of the dynamics constraint defining x_k (k >= 1; k = 0: of x_0 = x0).
  const StateVector& dynamicsMultiplier(int k) const { return nu_[static_cast<std::size_t>(k)]; }
  /// Bound multipliers of x_k (lower, upper) and of u_k; 0 where a bound is absent.
  const StateVector& stateLowerMultiplier(int k) const { return x_bounds_[k].lambda_lower; }
  const StateVector& stateUpperMultiplier(int k) const { return x_bounds_[k].lambda_upper; }
  const InputVector& inputLowerMultiplier(int k) const { return u_bounds_[k].lambda_lower; }
  const InputVector& inputUpperMultiplier(int k) const { return u_bounds_[k].lambda_upper; }
  /// Multipliers of stage k's general rows (lower, upper); 0 where a bound is absent.
  const RowVector& generalLowerMultiplier(int k) const { return g_bounds_[k].lambda_lower; }
  const RowVector& generalUpperMultiplier(int k) const { return g_bounds_[k].lambda_upper; }
  /// Stage k's general rows C x_k + D u_k at the iterate.
  const RowVector& generalRows(int k) const { return g_[static_cast<std::size_t>(k)]; }
  int iterations() const { return iterations_; }
  /// The largest violation of the dynamics, bounds and rows at the last residual check.
  double primalResidual() const { return primal_residual_; }
  /// Whether the last solve's solution is the polished one.
  bool polished() const { return polished_; }

 private:
  /// Slacks, multipliers and their Newton steps of one vector's bounds.
  template <int Size>
  struct Bounds {
    using Vector = Eigen::Matrix<double, Size, 1>;
    Vector has_lower = Vector::Zero(), has_upper = Vector::Zero();  ///< 1 where present
    Vector t_lower = Vector::Ones(), t_upper = Vector::Ones();
    Vector lambda_lower = Vector::Zero(), lambda_upper = Vector::Zero();
    Vector dt_lower = Vector::Zero(), dt_upper = Vector::Zero();
    Vector dlambda_lower = Vector::Zero(), dlambda_upper = Vector::Zero();
    Vector r_lower = Vector::Zero(), r_upper = Vector::Zero();  ///< z - lb - t, ub - z - t

    /// Starts from z: each slack its distance to the bound, but at least `floor` (a bound
    /// z is near or beyond starts violated by the difference); each multiplier mu0 / slack
    /// (t lambda = mu0).
    void reset(const Vector& lower, const Vector& upper, const Vector& z, double floor,
               double mu0) {
      for (int i = 0; i < Size; ++i) {
        has_lower(i) = lower(i) > -kInfinity ? 1.0 : 0.0;
        has_upper(i) = upper(i) < kInfinity ? 1.0 : 0.0;
        t_lower(i) = has_lower(i) > 0.0 ? std::max(floor, z(i) - lower(i)) : 1.0;
        t_upper(i) = has_upper(i) > 0.0 ? std::max(floor, upper(i) - z(i)) : 1.0;
      }
      lambda_lower = mu0 * has_lower.cwiseQuotient(t_lower);
      lambda_upper = mu0 * has_upper.cwiseQuotient(t_upper);
    }
    void residuals(const Vector& z, const Vector& lower, const Vector& upper) {
      r_lower = has_lower.cwiseProduct(z - lower - t_lower);
      r_upper = has_upper.cwiseProduct(upper - z - t_upper);
    }
    /// The Hessian diagonal lambda / t and the gradient the eliminated bounds add, for the
    /// complementarity target t lambda -> target (with the corrector's second-order term if
    /// `correct`); keeps the complementarity residuals for recover().
    void condense(double target, bool correct, Vector& diagonal, Vector& gradient) {
      c_lower = t_lower.cwiseProduct(lambda_lower).array() - target;
      c_upper = t_upper.cwiseProduct(lambda_upper).array() - target;
      if (correct) {
        c_lower += affine_dt_lower.cwiseProduct(affine_dlambda_lower);
        c_upper += affine_dt_upper.cwiseProduct(affine_dlambda_upper);
      }
      const Vector w_lower = has_lower.cwiseProduct(lambda_lower.cwiseQuotient(t_lower));
      const Vector w_upper = has_upper.cwiseProduct(lambda_upper.cwiseQuotient(t_upper));
      diagonal = w_lower + w_upper;
      // -lambda_l + lambda_u (stationarity) + the eliminated steps' constant parts.
      gradient =
          -lambda_lower + lambda_upper + has_lower.cwiseProduct(c_lower.cwiseQuotient(t_lower)) +
          w_lower.cwiseProduct(r_lower) - has_upper.cwiseProduct(c_upper.cwiseQuotient(t_upper)) -
          w_upper.cwiseProduct(r_upper);
    }
    /// Given the variable's step dz, the slack and multiplier steps for the target of the
    /// last condense(); the predictor's (not `correct`) are kept for the corrector.
    void recover(const Vector& dz, bool correct) {
      dt_lower = has_lower.cwiseProduct(dz + r_lower);
      dt_upper = has_upper.cwiseProduct(-dz + r_upper);
      dlambda_lower = -has_lower.cwiseProduct(
          (c_lower + lambda_lower.cwiseProduct(dt_lower)).cwiseQuotient(t_lower));
      dlambda_upper = -has_upper.cwiseProduct(
          (c_upper + lambda_upper.cwiseProduct(dt_upper)).cwiseQuotient(t_upper));
      if (!correct) {
        affine_dt_lower = dt_lower;
        affine_dt_upper = dt_upper;
        affine_dlambda_lower = dlambda_lower;
        affine_dlambda_upper = dlambda_upper;
      }
    }
    /// The largest step in (0, cap] keeping slacks and multipliers positive (times cap).
    double maxStep(double fraction) const {
      double alpha = 1.0;
      for (int i = 0; i < Size; ++i) {
        if (has_lower(i) > 0.0) {
          if (dt_lower(i) < 0.0) alpha = std::min(alpha, -fraction * t_lower(i) / dt_lower(i));
          if (dlambda_lower(i) < 0.0) {
            alpha = std::min(alpha, -fraction * lambda_lower(i) / dlambda_lower(i));
          }
        }
        if (has_upper(i) > 0.0) {
          if (dt_upper(i) < 0.0) alpha = std::min(alpha, -fraction * t_upper(i) / dt_upper(i));
          if (dlambda_upper(i) < 0.0) {
            alpha = std::min(alpha, -fraction * lambda_upper(i) / dlambda_upper(i));
          }
        }
      }
      return alpha;
    }
    double complementarity(double alpha) const {
      return (has_lower.cwiseProduct(t_lower + alpha * dt_lower))
                 .dot(lambda_lower + alpha * dlambda_lower) +
             (has_upper.cwiseProduct(t_upper + alpha * dt_upper))
                 .dot(lambda_upper + alpha * dlambda_upper);
    }
    int count() const { return static_cast<int>(has_lower.sum() + has_upper.sum()); }
    /// The polish's guess of the active set: +1 on the lower bound, -1 on the upper, 0 not
    /// active, by multiplier above slack.
    void guessActive() {
      for (int i = 0; i < Size; ++i) {
        side(i) = has_lower(i) > 0.0 && lambda_lower(i) > t_lower(i)   ? 1.0
                  : has_upper(i) > 0.0 && lambda_upper(i) > t_upper(i) ? -1.0
                                                                       : 0.0;
      }
      shift.setZero();
    }
    /// The bound each side pins to (0 where none), moved by the refinement's shift.
    Vector pinTarget(const Vector& lower, const Vector& upper) const {
      return (side.array() > 0.0)
          .select(lower + shift, (side.array() < 0.0).select(upper + shift, Vector::Zero()));
    }
    /// The penalty forces of the pinned bounds (>= 0 when they push the right way).
    Vector forces(const Vector& z, const Vector& lower, const Vector& upper, double rho) const {
      return rho * side.cwiseProduct(pinTarget(lower, upper) - z);
    }
    /// Moves each pinned target by the distance z missed its bound by, so that the next
    /// solve (an augmented-Lagrangian step) lands on the bound itself.
    void refine(const Vector& z, const Vector& lower, const Vector& upper) {
      const Vector bound = (side.array() > 0.0).select(lower, upper);
      shift += side.cwiseAbs().cwiseProduct(bound - z);
    }
    /// One active-set correction after a polish solve gave z: a pinned bound whose penalty
    /// force rho (bound - z) pulls the wrong way by more than `force_slack` is released, a
    /// free bound violated by more than `slack` is pinned. Returns whether anything changed.
    bool review(const Vector& z, const Vector& lower, const Vector& upper, double rho,
                double force_slack, double slack) {
      const Vector force = forces(z, lower, upper, rho);
      bool changed = false;
      for (int i = 0; i < Size; ++i) {
        const double bound = side(i) > 0.0 ? lower(i) : upper(i);
        if (side(i) != 0.0 && force(i) < -force_slack * (1.0 + std::abs(bound))) {
          side(i) = 0.0;
          changed = true;
        } else if (side(i) == 0.0 && has_lower(i) > 0.0 && z(i) < lower(i) - slack) {
          side(i) = 1.0;
          changed = true;
        } else if (side(i) == 0.0 && has_upper(i) > 0.0 && z(i) > upper(i) + slack) {
          side(i) = -1.0;
          changed = true;
        }
      }
      return changed;
    }
    /// After an accepted polish: multipliers the penalty forces on the pinned bounds, 0 on
    /// the others; slacks the distances.
    void pinned(const Vector& z, const Vector& lower, const Vector& upper, double rho) {
      const Vector force = forces(z, lower, upper, rho).cwiseMax(0.0);
      for (int i = 0; i < Size; ++i) {
        lambda_lower(i) = side(i) > 0.0 ? force(i) : 0.0;
        lambda_upper(i) = side(i) < 0.0 ? force(i) : 0.0;
        t_lower(i) = has_lower(i) > 0.0 ? std::max(0.0, z(i) - lower(i)) : 1.0;
        t_upper(i) = has_upper(i) > 0.0 ? std::max(0.0, upper(i) - z(i)) : 1.0;
      }
    }
    void step(double alpha) {
      t_lower += alpha * dt_lower;
      t_upper += alpha * dt_upper;
      lambda_lower += alpha * dlambda_lower;
      lambda_upper += alpha * dlambda_upper;
    }
    Vector c_lower = Vector::Zero(), c_upper = Vector::Zero();  ///< t lambda - target (+ corr.)
    Vector side = Vector::Zero();   ///< the polish's active set (see guessActive())
    Vector shift = Vector::Zero();  ///< the pinned targets' refinement (see refine())
    Vector affine_dt_lower = Vector::Zero(), affine_dt_upper = Vector::Zero();
    Vector affine_dlambda_lower = Vector::Zero(), affine_dlambda_upper = Vector::Zero();
  };

  /// When a Newton step cannot be factorised: far from the solution the QP is not convex;
  /// close to it (residuals and mu below sqrt(tolerance)) the barrier terms have outgrown
  /// the recursion's precision, and the polish finishes the solve.
  QpStatus nearlyDone(double mu) {
    const double close = std::sqrt(settings_.tolerance);
    if (residualNorm() <= close && mu <= close && settings_.polish_penalty > 0.0 && polish()) {
      polished_ = true;
      return QpStatus::kSolved;
    }
    return QpStatus::kNonConvex;
  }

  /// Resets the iterate; false if some bound pair crosses.
  bool initialise(const StateVector& x0) {
    const int n = stages();
    if (!((x_lb_.array() <= x_ub_.array()).all() && (u_lb_.array() <= u_ub_.array()).all())) {
      return false;
    }
    x_[0] = x0;
    bound_count_ = 0;
    for (int k = 0; k < n; ++k) {  // the Newton steps' dynamics are the QP's
      newton_.stage(k).a = qp_.stage(k).a;
      newton_.stage(k).b = qp_.stage(k).b;
    }
    const double floor = settings_.initial_slack_floor;
    const double mu0 = settings_.initial_complementarity;
    for (int k = 0; k <= n; ++k) {
      const Constraints& g = general_[k];
      if (!(g.lower.array() <= g.upper.array()).all()) return false;
      if (k > 0) {
        x_bounds_[k].reset(x_lb_, x_ub_, x_[k], floor, mu0);
      } else {
        x_bounds_[k].reset(StateVector::Constant(-kInfinity), StateVector::Constant(kInfinity),
                           x_[k], floor, mu0);
      }
      g_bounds_[k].reset(g.lower, g.upper, rows(k, x_[k], k < n ? u_[k] : InputVector::Zero()),
                         floor, mu0);
      bound_count_ += x_bounds_[k].count() + g_bounds_[k].count();
      if (k < n) {
        u_bounds_[k].reset(u_lb_, u_ub_, u_[k], floor, mu0);
        bound_count_ += u_bounds_[k].count();
      }
    }
    return true;
  }

  double meanComplementarity() const { return complementarityAfter(0.0); }

  double complementarityAfter(double alpha) const {
    if (bound_count_ == 0) return 0.0;
    double total = 0.0;
    for (int k = 0; k <= stages(); ++k) {
      total += x_bounds_[k].complementarity(alpha) + g_bounds_[k].complementarity(alpha);
      if (k < stages()) total += u_bounds_[k].complementarity(alpha);
    }
    return total / bound_count_;
  }

  /// C x_k + D u_k of stage k (C x_N at the terminal node) for the given x and u.
  RowVector rows(int k, const StateVector& x, const InputVector& u) const {
    const Constraints& g = general_[k];
    return k < stages() ? RowVector(g.c * x + g.d * u) : RowVector(g.c * x);
  }

  /// Stationarity, dynamics and constraint residuals (inf norm); keeps the primal part in
  /// primal_residual_ and refreshes the constraints' residuals.
  double residualNorm() {
    const int n = stages();
    double primal = 0.0, dual = 0.0;
    auto worst = [](double& into, const auto& v) {
      into = std::max(into, v.template lpNorm<Eigen::Infinity>());
    };
    for (int k = 0; k <= n; ++k) {
      const Constraints& g = general_[k];
      g_[k] = rows(k, x_[k], k < n ? u_[k] : InputVector::Zero());
      g_bounds_[k].residuals(g_[k], g.lower, g.upper);
      worst(primal, g_bounds_[k].r_lower);
      worst(primal, g_bounds_[k].r_upper);
      x_bounds_[k].residuals(x_[k], k > 0 ? x_lb_ : StateVector::Zero(),
                             k > 0 ? x_ub_ : StateVector::Zero());
      worst(primal, x_bounds_[k].r_lower);
      worst(primal, x_bounds_[k].r_upper);
      const RowVector g_force = g_bounds_[k].lambda_upper - g_bounds_[k].lambda_lower;
      StateVector gx;
      if (k < n) {
        const LqStage<Nx, Nu>& s = qp_.stage(k);
        u_bounds_[k].residuals(u_[k], u_lb_, u_ub_);
        worst(primal, u_bounds_[k].r_lower);
        worst(primal, u_bounds_[k].r_upper);
        // The gradient at the iterate without the multipliers, and the dynamics' defect:
        // kept for the predictor's Newton step at this iterate (and its corrector's).
        iterate_r_u_[k] = s.r_uu * u_[k] + s.s_ux * x_[k] + s.r_u;
        iterate_q_x_[k] = s.q_xx * x_[k] + s.s_ux.transpose() * u_[k] + s.q_x;
        StateVector& defect = newton_.stage(k).offset;
        defect = s.a * x_[k] + s.b * u_[k] + s.offset - x_[k + 1];
        const InputVector gu = iterate_r_u_[k] + s.b.transpose() * nu_[k + 1] -
                               u_bounds_[k].lambda_lower + u_bounds_[k].lambda_upper +
                               g.d.transpose() * g_force;
        worst(dual, gu);
        worst(primal, defect);
        gx = iterate_q_x_[k] + s.a.transpose() * nu_[k + 1];
      } else {
        gx = qp_.terminalHessian() * x_[k] + qp_.terminalGradient();
      }
      if (k > 0) {
        gx += -nu_[k] - x_bounds_[k].lambda_lower + x_bounds_[k].lambda_upper +
              g.c.transpose() * g_force;
        worst(dual, gx);
      }
    }
    primal_residual_ = primal;
    return std::max(primal, dual);
  }

  /// Adds stage k's general rows, condensed to the weight `w` in row space, to the Newton
  /// step's Hessian (terminal node: x only, `stage` null).
  void addRowsHessian(int k, const RowVector& w, Eigen::Matrix<double, Nx, Nx>& q_xx,
                      LqStage<Nx, Nu>* stage) const {
    const Constraints& g = general_[k];
    // Row by row, a rank-one term each; a row without bounds (or not pinned) has w = 0.
    for (int i = 0; i < Ng; ++i) {
      if (w(i) == 0.0) continue;
      const Eigen::Matrix<double, 1, Nx> wc = w(i) * g.c.row(i);
      q_xx.noalias() += g.c.row(i).transpose() * wc;
      if (stage != nullptr) {
        stage->r_uu.noalias() += w(i) * g.d.row(i).transpose() * g.d.row(i);
        stage->s_ux.noalias() += g.d.row(i).transpose() * wc;
      }
    }
  }
  /// The same for the rows' gradient `gradient` in row space.
  void addRowsGradient(int k, const RowVector& gradient, StateVector& q_x,
                       LqStage<Nx, Nu>* stage) const {
    const Constraints& g = general_[k];
    q_x.noalias() += g.c.transpose() * gradient;
    if (stage != nullptr) stage->r_u.noalias() += g.d.transpose() * gradient;
  }

  /// One Newton step towards t lambda = target (the corrector's if `correct`), into
  /// newton_ (steps of x and u, new dynamics multipliers) and the constraints' steps. The
  /// iterate's gradient without the multipliers (the LQ step returns the new ones) and its
  /// dynamics' defects are residualNorm()'s, which must have run at this iterate.
  bool newtonStep(double target, bool correct) {
    const int n = stages();
    StateVector diagonal_x, gradient_x;
    InputVector diagonal_u, gradient_u;
    RowVector diagonal_g, gradient_g;
    // The corrector's matrix is the predictor's: only the right-hand side is new.
    const bool matrices = !correct;
    for (int k = 0; k < n; ++k) {
      const LqStage<Nx, Nu>& s = qp_.stage(k);
      LqStage<Nx, Nu>& d = newton_.stage(k);
      x_bounds_[k].condense(target, correct, diagonal_x, gradient_x);
      u_bounds_[k].condense(target, correct, diagonal_u, gradient_u);
      g_bounds_[k].condense(target, correct, diagonal_g, gradient_g);
      if (matrices) {  // (A and B were copied at the start)
        d.q_xx = s.q_xx;
        d.q_xx.diagonal() += diagonal_x;
        d.r_uu = s.r_uu;
        d.r_uu.diagonal() += diagonal_u;
        d.s_ux = s.s_ux;
        addRowsHessian(k, diagonal_g, d.q_xx, &d);
      }
      // Plus what the bounds and rows add.
      d.q_x = iterate_q_x_[k] + gradient_x;
      d.r_u = iterate_r_u_[k] + gradient_u;
      addRowsGradient(k, gradient_g, d.q_x, &d);
    }
    x_bounds_[n].condense(target, correct, diagonal_x, gradient_x);
    g_bounds_[n].condense(target, correct, diagonal_g, gradient_g);
    if (matrices) {
      newton_.terminalHessian() = qp_.terminalHessian();
      newton_.terminalHessian().diagonal() += diagonal_x;
      addRowsHessian(n, diagonal_g, newton_.terminalHessian(), nullptr);
      if (!newton_.factorise()) return false;
    }
    newton_.terminalGradient() =
        qp_.terminalHessian() * x_[n] + qp_.terminalGradient() + gradient_x;
    addRowsGradient(n, gradient_g, newton_.terminalGradient(), nullptr);
    newton_.solveFactorised(StateVector::Zero());
    for (int k = 0; k <= n; ++k) {
      x_bounds_[k].recover(newton_.x(k), correct);
      const InputVector du = k < n ? InputVector(newton_.u(k)) : InputVector::Zero();
      g_bounds_[k].recover(rows(k, newton_.x(k), du), correct);
      if (k < n) u_bounds_[k].recover(du, correct);
    }
    return true;
  }

  double stepLength(double fraction) const {
    double alpha = 1.0;
    for (int k = 0; k <= stages(); ++k) {
      alpha = std::min({alpha, x_bounds_[k].maxStep(fraction), g_bounds_[k].maxStep(fraction)});
      if (k < stages()) alpha = std::min(alpha, u_bounds_[k].maxStep(fraction));
    }
    return alpha;
  }

  /// Pins the active bounds of a variable by the penalty rho: its Hessian diagonal, and its
  /// gradient (to the bounds' targets).
  template <int Size, class Hessian>
  static void pinHessian(const Bounds<Size>& bounds, double rho, Hessian& hessian) {
    hessian.diagonal() += rho * bounds.side.cwiseAbs();
  }
  template <int Size, class Gradient>
  static void pinGradient(const Bounds<Size>& bounds, const Eigen::Matrix<double, Size, 1>& lower,
                          const Eigen::Matrix<double, Size, 1>& upper, double rho,
                          Gradient& gradient) {
    gradient -= rho * bounds.side.cwiseAbs().cwiseProduct(bounds.pinTarget(lower, upper));
  }

  /// The LQ problem of the polish's active set (pinned by the penalty rho), solved; with
  /// `gradients_only` only the pinned targets moved since the last call (the refinement),
  /// so the factorisation is kept.
  bool solvePinned(double rho, bool gradients_only) {
    const int n = stages();
    for (int k = 0; k <= n; ++k) {
      const bool terminal = k == n;
      LqStage<Nx, Nu>* d = terminal ? nullptr : &newton_.stage(k);
      auto& q_xx = terminal ? newton_.terminalHessian() : d->q_xx;
      auto& q_x = terminal ? newton_.terminalGradient() : d->q_x;
      const Bounds<Ng>& g = g_bounds_[k];
      const RowVector w = rho * g.side.cwiseAbs();
      const RowVector g_target = g.pinTarget(general_[k].lower, general_[k].upper);
      if (!terminal) {
        const LqStage<Nx, Nu>& s = qp_.stage(k);
        if (!gradients_only) {
          *d = s;
          pinHessian(u_bounds_[k], rho, d->r_uu);
        }
        d->q_x = s.q_x;
        d->r_u = s.r_u;
        pinGradient(u_bounds_[k], u_lb_, u_ub_, rho, d->r_u);
      } else {
        if (!gradients_only) newton_.terminalHessian() = qp_.terminalHessian();
        newton_.terminalGradient() = qp_.terminalGradient();
      }
      if (k > 0) {
        if (!gradients_only) pinHessian(x_bounds_[k], rho, q_xx);
        pinGradient(x_bounds_[k], x_lb_, x_ub_, rho, q_x);
      }
      if (!gradients_only) addRowsHessian(k, w, q_xx, d);
      addRowsGradient(k, RowVector(-w.cwiseProduct(g_target)), q_x, d);
    }
    if (!gradients_only && !newton_.factorise()) return false;
    newton_.solveFactorised(x_[0]);
    return true;
  }

  /// The active set's exact solution up to multiplier / penalty: guessed from the interior
  /// point, then corrected (wrongly pinned bounds released, violated ones pinned) until
  /// consistent, in at most a few rounds. Kept, with its multipliers, if consistent.
  bool polish() {
    const int n = stages();
    const double rho = settings_.polish_penalty;
    // A penalty force is resolved to about rho * eps * |bound|; below a few times that its
    // sign means nothing.
    const double force_slack = 16.0 * rho * std::numeric_limits<double>::epsilon();
    const double slack = 10.0 * settings_.tolerance;
    for (int k = 0; k <= n; ++k) {
      x_bounds_[k].guessActive();
      g_bounds_[k].guessActive();
      if (k < n) u_bounds_[k].guessActive();
    }
    bool consistent = false;
    for (int round = 0; round < settings_.polish_rounds && !consistent; ++round) {
      if (!solvePinned(rho, false)) return false;
      bool changed = false;
      for (int k = 0; k <= n; ++k) {
        const InputVector u = k < n ? InputVector(newton_.u(k)) : InputVector::Zero();
        if (k > 0) {
          changed |= x_bounds_[k].review(newton_.x(k), x_lb_, x_ub_, rho, force_slack, slack);
        }
        if (k < n) changed |= u_bounds_[k].review(u, u_lb_, u_ub_, rho, force_slack, slack);
        changed |= g_bounds_[k].review(rows(k, newton_.x(k), u), general_[k].lower,
                                       general_[k].upper, rho, force_slack, slack);
      }
      consistent = !changed;
    }
    if (!consistent) return false;
    // Augmented-Lagrangian refinement: the penalty leaves each pinned bound missed by its
    // multiplier / rho; aiming past it by that much lands on it.
    for (int round = 0; round < settings_.polish_refinements; ++round) {
      for (int k = 0; k <= n; ++k) {
        const InputVector u = k < n ? InputVector(newton_.u(k)) : InputVector::Zero();
        if (k > 0) x_bounds_[k].refine(newton_.x(k), x_lb_, x_ub_);
        if (k < n) u_bounds_[k].refine(u, u_lb_, u_ub_);
        g_bounds_[k].refine(rows(k, newton_.x(k), u), general_[k].lower, general_[k].upper);
      }
      if (!solvePinned(rho, true)) return false;
    }
    // Accept: the active constraints' multipliers are the penalty forces.
    for (int k = 0; k <= n; ++k) {
      x_[k] = newton_.x(k);
      nu_[k] = newton_.lambda(k);
      if (k > 0) x_bounds_[k].pinned(x_[k], x_lb_, x_ub_, rho);
      if (k < n) {
        u_[k] = newton_.u(k);
        u_bounds_[k].pinned(u_[k], u_lb_, u_ub_, rho);
      }
      g_[k] = rows(k, x_[k], k < n ? u_[k] : InputVector::Zero());
      g_bounds_[k].pinned(g_[k], general_[k].lower, general_[k].upper, rho);
    }
    return true;
  }

  StructuredQpSettings settings_;
  bool polished_ = false;
  RiccatiSolver<Nx, Nu> qp_;      ///< the QP's own terms (its solve() is not used)
  RiccatiSolver<Nx, Nu> newton_;  ///< the Newton step's LQ problem
  std::vector<StateVector> x_;
  std::vector<InputVector> u_;
  std::vector<StateVector> nu_;
  std::vector<Bounds<Nx>> x_bounds_;
  std::vector<Bounds<Nu>> u_bounds_;
  std::vector<Constraints> general_;
  std::vector<Bounds<Ng>> g_bounds_;
  std::vector<RowVector> g_;  ///< the general rows at the iterate
  /// The QP's gradient at the iterate (Q x + S' u + q, R u + S x + r), kept by
  /// residualNorm() for the Newton steps at the same iterate.
  std::vector<StateVector> iterate_q_x_;
  std::vector<InputVector> iterate_r_u_;
  StateVector x_lb_, x_ub_;
  InputVector u_lb_, u_ub_;
  int bound_count_ = 0;
  int iterations_ = 0;
  double primal_residual_ = 0.0;
};

}  // namespace kart
