#pragma once
// An interior-point solver for OCP-structured QPs (issue 7, first part: box bounds):
//
//   min  sum_k 1/2 [x_k; u_k]' [Q_k S_k'; S_k R_k] [x_k; u_k] + q_k' x_k + r_k' u_k
//        + 1/2 x_N' Q_N x_N + q_N' x_N
//   s.t. x_{k+1} = A_k x_k + B_k u_k + b_k,   x_0 = x0,
//        x_lb <= x_k <= x_ub (k = 1..N),   u_lb <= u_k <= u_ub (k = 0..N-1).
//
// Primal-dual, infeasible start, Mehrotra predictor-corrector. Each bound i of a variable
// z has a slack t_i = z - lb (or ub - z) > 0 and a multiplier lambda_i > 0; eliminating
// them leaves, per Newton step, an equality-constrained LQ problem whose Hessian has the
// diagonal lambda / t added, solved by the Riccati recursion (controller/riccati.h). At
// convergence a polish re-solves the active set exactly (active bounds pinned by a
// penalty), since an interior point is only sqrt(mu)-accurate along weakly active bounds.
// All memory is sized at construction; solve() allocates nothing. Bounds beyond +-1e19
// are absent. Still to come (issue 7): general linear constraints, soft constraints.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "controller/riccati.h"

namespace kart {

/// How a structured QP solve ended: solved, out of iterations, or failed (a Newton step
/// could not be factorised, or the iterate is no longer finite).
enum class QpStatus { kSolved, kIterationLimit, kFailed };

/// Settings of the interior-point iterations.
struct StructuredQpSettings {
  int max_iterations = 50;  ///< interior-point iterations at most
  double tolerance = 1e-9;  ///< on every residual (inf norm) and the mean complementarity
  double fraction_to_boundary = 0.995;
  /// After convergence, re-solve with the active bounds pinned by this quadratic penalty
  /// and the others dropped (0: no polish). An interior point is only sqrt(mu)-accurate
  /// along weakly active bounds; the polish gives the active set's exact solution up to
  /// multiplier / penalty.
  double polish_penalty = 1e10;
};

/// The solver of one QP shape (nx states, nu inputs, N stages). Not thread-safe.
template <int Nx, int Nu>
class StructuredQpSolver {
 public:
  using StateVector = Eigen::Matrix<double, Nx, 1>;
  using InputVector = Eigen::Matrix<double, Nu, 1>;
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
        u_bounds_(stages) {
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

  /// Solves from x_0 = x0. Returns the status; the iterate is the solution if kSolved.
  QpStatus solve(const StateVector& x0) {
    const int n = stages();
    polished_ = false;
    initialise(x0);
    for (iterations_ = 0; iterations_ < settings_.max_iterations; ++iterations_) {
      const double mu = meanComplementarity();
      if (residualNorm() <= settings_.tolerance && mu <= settings_.tolerance) {
        if (settings_.polish_penalty > 0.0) polished_ = polish();
        return QpStatus::kSolved;
      }
      // Predictor (affine scaling): the Newton step for t lambda = 0.
      if (!newtonStep(0.0, false)) return QpStatus::kFailed;
      const double alpha_affine = stepLength(1.0);
      const double mu_affine = complementarityAfter(alpha_affine);
      const double sigma = std::pow(std::clamp(mu_affine / std::max(mu, 1e-300), 0.0, 1.0), 3);
      // Corrector: centring sigma mu and the predictor's second-order term.
      if (!newtonStep(sigma * mu, true)) return QpStatus::kFailed;
      const double alpha = stepLength(settings_.fraction_to_boundary);
      for (int k = 0; k <= n; ++k) {
        if (k > 0) x_[k] += alpha * newton_.x(k);
        nu_[k] = (1.0 - alpha) * nu_[k] + alpha * newton_.lambda(k);
        x_bounds_[k].step(alpha);
        if (k < n) {
          u_[k] += alpha * newton_.u(k);
          u_bounds_[k].step(alpha);
        }
      }
      if (!std::isfinite(residualNorm())) return QpStatus::kFailed;
    }
    return residualNorm() <= settings_.tolerance && meanComplementarity() <= settings_.tolerance
               ? QpStatus::kSolved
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
  int iterations() const { return iterations_; }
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

    void reset(const Vector& lower, const Vector& upper) {
      for (int i = 0; i < Size; ++i) {
        has_lower(i) = lower(i) > -kInfinity ? 1.0 : 0.0;
        has_upper(i) = upper(i) < kInfinity ? 1.0 : 0.0;
      }
      t_lower = Vector::Ones();
      t_upper = Vector::Ones();
      lambda_lower = has_lower;
      lambda_upper = has_upper;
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
    /// After a polish: multipliers rho (bound - z) on the active bounds, 0 on the others,
    /// slacks the distances.
    void pinned(const Vector& z, const Vector& lower, const Vector& upper, double rho) {
      for (int i = 0; i < Size; ++i) {
        const bool low = has_lower(i) > 0.0 && lambda_lower(i) > t_lower(i);
        const bool up = !low && has_upper(i) > 0.0 && lambda_upper(i) > t_upper(i);
        lambda_lower(i) = low ? std::max(0.0, rho * (lower(i) - z(i))) : 0.0;
        lambda_upper(i) = up ? std::max(0.0, rho * (z(i) - upper(i))) : 0.0;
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
    Vector affine_dt_lower = Vector::Zero(), affine_dt_upper = Vector::Zero();
    Vector affine_dlambda_lower = Vector::Zero(), affine_dlambda_upper = Vector::Zero();
  };

  void initialise(const StateVector& x0) {
    const int n = stages();
    x_[0] = x0;
    for (int k = 0; k <= n; ++k) {
      if (k > 0) {
        x_bounds_[k].reset(x_lb_, x_ub_);
      } else {
        x_bounds_[k].reset(StateVector::Constant(-kInfinity), StateVector::Constant(kInfinity));
      }
      if (k < n) u_bounds_[k].reset(u_lb_, u_ub_);
    }
    bound_count_ = 0;
    for (int k = 0; k <= n; ++k) {
      bound_count_ += x_bounds_[k].count() + (k < n ? u_bounds_[k].count() : 0);
    }
  }

  double meanComplementarity() const {
    if (bound_count_ == 0) return 0.0;
    return complementarityAfter(0.0);
  }

  double complementarityAfter(double alpha) const {
    if (bound_count_ == 0) return 0.0;
    double total = 0.0;
    for (int k = 0; k <= stages(); ++k) {
      total += x_bounds_[k].complementarity(alpha);
      if (k < stages()) total += u_bounds_[k].complementarity(alpha);
    }
    return total / bound_count_;
  }

  /// Stationarity, dynamics and bound residuals (inf norm); also refreshes the bounds'
  /// primal residuals.
  double residualNorm() {
    const int n = stages();
    double worst = 0.0;
    for (int k = 0; k <= n; ++k) {
      x_bounds_[k].residuals(x_[k], k > 0 ? x_lb_ : StateVector::Zero(),
                             k > 0 ? x_ub_ : StateVector::Zero());
      worst = std::max({worst, x_bounds_[k].r_lower.template lpNorm<Eigen::Infinity>(),
                        x_bounds_[k].r_upper.template lpNorm<Eigen::Infinity>()});
      StateVector gx;
      if (k < n) {
        const LqStage<Nx, Nu>& s = qp_.stage(k);
        u_bounds_[k].residuals(u_[k], u_lb_, u_ub_);
        worst = std::max({worst, u_bounds_[k].r_lower.template lpNorm<Eigen::Infinity>(),
                          u_bounds_[k].r_upper.template lpNorm<Eigen::Infinity>()});
        const InputVector gu = s.r_uu * u_[k] + s.s_ux * x_[k] + s.r_u +
                               s.b.transpose() * nu_[k + 1] - u_bounds_[k].lambda_lower +
                               u_bounds_[k].lambda_upper;
        worst = std::max(worst, gu.template lpNorm<Eigen::Infinity>());
        const StateVector defect = s.a * x_[k] + s.b * u_[k] + s.offset - x_[k + 1];
        worst = std::max(worst, defect.template lpNorm<Eigen::Infinity>());
        gx = s.q_xx * x_[k] + s.s_ux.transpose() * u_[k] + s.q_x + s.a.transpose() * nu_[k + 1];
      } else {
        gx = qp_.terminalHessian() * x_[k] + qp_.terminalGradient();
      }
      if (k > 0) {
        gx += -nu_[k] - x_bounds_[k].lambda_lower + x_bounds_[k].lambda_upper;
        worst = std::max(worst, gx.template lpNorm<Eigen::Infinity>());
      }
    }
    return worst;
  }

  /// One Newton step towards t lambda = target (the corrector's if `correct`), into
  /// newton_ (steps of x and u, new dynamics multipliers) and the bounds' steps.
  bool newtonStep(double target, bool correct) {
    const int n = stages();
    StateVector diagonal_x, gradient_x;
    InputVector diagonal_u, gradient_u;
    for (int k = 0; k < n; ++k) {
      const LqStage<Nx, Nu>& s = qp_.stage(k);
      LqStage<Nx, Nu>& d = newton_.stage(k);
      x_bounds_[k].condense(target, correct, diagonal_x, gradient_x);
      u_bounds_[k].condense(target, correct, diagonal_u, gradient_u);
      d.q_xx = s.q_xx;
      d.q_xx.diagonal() += diagonal_x;
      d.r_uu = s.r_uu;
      d.r_uu.diagonal() += diagonal_u;
      d.s_ux = s.s_ux;
      d.a = s.a;
      d.b = s.b;
      // The gradient at the iterate without the dynamics multipliers (the LQ step returns
      // the new ones), plus what the bounds add.
      d.q_x = s.q_xx * x_[k] + s.s_ux.transpose() * u_[k] + s.q_x + gradient_x;
      d.r_u = s.r_uu * u_[k] + s.s_ux * x_[k] + s.r_u + gradient_u;
      d.offset = s.a * x_[k] + s.b * u_[k] + s.offset - x_[k + 1];
    }
    x_bounds_[n].condense(target, correct, diagonal_x, gradient_x);
    newton_.terminalHessian() = qp_.terminalHessian();
    newton_.terminalHessian().diagonal() += diagonal_x;
    newton_.terminalGradient() =
        qp_.terminalHessian() * x_[n] + qp_.terminalGradient() + gradient_x;
    if (!newton_.solve(StateVector::Zero())) return false;
    for (int k = 0; k <= n; ++k) {
      x_bounds_[k].recover(newton_.x(k), correct);
      if (k < n) u_bounds_[k].recover(newton_.u(k), correct);
    }
    return true;
  }

  double stepLength(double fraction) const {
    double alpha = 1.0;
    for (int k = 0; k <= stages(); ++k) {
      alpha = std::min(alpha, x_bounds_[k].maxStep(fraction));
      if (k < stages()) alpha = std::min(alpha, u_bounds_[k].maxStep(fraction));
    }
    return alpha;
  }

  /// Pins the active bounds (multiplier above the slack) of `bounds` by the penalty rho in
  /// the diagonal `hessian` and the gradient; others are dropped.
  template <int Size, class Hessian, class Gradient>
  static void pin(const Bounds<Size>& bounds, const Eigen::Matrix<double, Size, 1>& lower,
                  const Eigen::Matrix<double, Size, 1>& upper, double rho, Hessian&& hessian,
                  Gradient&& gradient) {
    for (int i = 0; i < Size; ++i) {
      if (bounds.has_lower(i) > 0.0 && bounds.lambda_lower(i) > bounds.t_lower(i)) {
        hessian(i, i) += rho;
        gradient(i) -= rho * lower(i);
      } else if (bounds.has_upper(i) > 0.0 && bounds.lambda_upper(i) > bounds.t_upper(i)) {
        hessian(i, i) += rho;
        gradient(i) -= rho * upper(i);
      }
    }
  }

  /// The penalty-pinned solution of the active set; kept (with multipliers recomputed) if
  /// it satisfies every bound and its bound multipliers are non-negative.
  bool polish() {
    const int n = stages();
    const double rho = settings_.polish_penalty;
    for (int k = 0; k < n; ++k) {
      LqStage<Nx, Nu>& d = newton_.stage(k);
      d = qp_.stage(k);
      if (k > 0) pin(x_bounds_[k], x_lb_, x_ub_, rho, d.q_xx, d.q_x);
      pin(u_bounds_[k], u_lb_, u_ub_, rho, d.r_uu, d.r_u);
    }
    newton_.terminalHessian() = qp_.terminalHessian();
    newton_.terminalGradient() = qp_.terminalGradient();
    pin(x_bounds_[n], x_lb_, x_ub_, rho, newton_.terminalHessian(), newton_.terminalGradient());
    if (!newton_.solve(x_[0])) return false;
    const double slack = 10.0 * settings_.tolerance;
    for (int k = 0; k <= n; ++k) {
      if (k > 0 && !(((newton_.x(k) - x_lb_).array() >= -slack) &&
                     ((x_ub_ - newton_.x(k)).array() >= -slack))
                        .all()) {
        return false;
      }
      if (k < n && !(((newton_.u(k) - u_lb_).array() >= -slack) &&
                     ((u_ub_ - newton_.u(k)).array() >= -slack))
                        .all()) {
        return false;
      }
    }
    // Accept: the active bounds' multipliers are the penalty forces rho * (bound - z).
    for (int k = 0; k <= n; ++k) {
      x_[k] = newton_.x(k);
      nu_[k] = newton_.lambda(k);
      if (k > 0) x_bounds_[k].pinned(x_[k], x_lb_, x_ub_, rho);
      if (k < n) {
        u_[k] = newton_.u(k);
        u_bounds_[k].pinned(u_[k], u_lb_, u_ub_, rho);
      }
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
  StateVector x_lb_, x_ub_;
  InputVector u_lb_, u_ub_;
  int bound_count_ = 0;
  int iterations_ = 0;
};

}  // namespace kart
