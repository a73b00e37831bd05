#include "controller/ipopt_solver.h"

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/config.h"
#include "common/input_error.h"
#include "common/ipopt_application.h"

namespace kart {
namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr int kNodeSize = kStateSize + kInputSize;  // x_j then u_j
constexpr int kRowsPerInterval = kStateSize + 1;    // continuity, then the track row
/// Entries of a state block's lower triangle (the Gauss-Newton Hessian's per node).
constexpr int kStateTriangle = kStateSize * (kStateSize + 1) / 2;

/// The OCP as an Ipopt NLP (layout in ocp.h). Shooting results are cached per iterate.
class OcpNlp final : public Ipopt::TNLP {
 public:
  OcpNlp(const Ocp& ocp, const OcpData& data, double s0, const StateVector& x0,
         const OcpSolution* warm, bool exact_hessian, double regularisation)
      : ocp_(ocp),
        data_(data),
        s0_(s0),
        x0_(x0),
        warm_(warm),
        exact_hessian_(exact_hessian),
        regularisation_(regularisation),
        n_intervals_(ocp.intervals()),
        shots_(n_intervals_),
        a_(n_intervals_),
        b_(n_intervals_) {}

  int variables() const { return kNodeSize * n_intervals_ + kStateSize; }
  int constraints() const { return kRowsPerInterval * n_intervals_ + 1; }
  static int stateIndex(int j) { return kNodeSize * j; }
  static int inputIndex(int j) { return kNodeSize * j + kStateSize; }
  /// The first constraint row of interval j (the terminal track row for j = N).
  static int row(int j) { return kRowsPerInterval * j; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = variables();
    m = constraints();
    nnz_jac_g = n_intervals_ * (kStateSize * kNodeSize + kStateSize + 2) + 2;
    nnz_h_lag = exact_hessian_ ? n_intervals_ * (kNodeSize * (kNodeSize + 1) / 2) +
                                     static_cast<int>(terminalDiagonalEntries().size())
                               : n_intervals_ * (kStateTriangle + kInputSize) + kStateSize;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    const Box<kStateSize>& states = ocp_.stateBounds();
    const Box<kInputSize>& inputs = ocp_.inputBounds();
    for (int j = 0; j <= n_intervals_; ++j) {
      for (int i = 0; i < kStateSize; ++i) {
        // Node 0 is the measurement: fixed (Ipopt makes it a parameter).
        x_l[stateIndex(j) + i] = j == 0 ? x0_(i) : states.lower(i);
        x_u[stateIndex(j) + i] = j == 0 ? x0_(i) : states.upper(i);
      }
      if (j == n_intervals_) break;
      for (int i = 0; i < kInputSize; ++i) {
        x_l[inputIndex(j) + i] = inputs.lower(i);
        x_u[inputIndex(j) + i] = inputs.upper(i);
      }
    }
    for (int j = 0; j <= n_intervals_; ++j) {
      const auto [lower, upper] = ocp_.trackBounds(s0_ + ocp_.nodeOffset(j));
      const int track_row =
          j < n_intervals_ ? kRowsPerInterval * j + kStateSize : kRowsPerInterval * n_intervals_;
      g_l[track_row] = lower;
      g_u[track_row] = upper;
      if (j == n_intervals_) break;
      for (int i = 0; i < kStateSize; ++i) {
        g_l[kRowsPerInterval * j + i] = 0.0;
        g_u[kRowsPerInterval * j + i] = 0.0;
      }
    }
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u,
                          Index, bool init_lambda, Number* lambda) override {
    if (init_x) {
      const OcpTrajectory start = warm_ != nullptr ? warm_->primal : ocp_.coldStart(x0_);
      for (int j = 0; j <= n_intervals_; ++j) {
        Eigen::Map<StateVector>(x + stateIndex(j)) = j == 0 ? x0_ : start.x[j];
        if (j < n_intervals_) Eigen::Map<InputVector>(x + inputIndex(j)) = start.u[j];
      }
    }
    if (init_z || init_lambda) {
      if (warm_ == nullptr || !warm_->has_duals) return false;
      const OcpDuals& d = warm_->duals;
      for (int j = 0; j <= n_intervals_; ++j) {
        if (init_z) {
          Eigen::Map<StateVector>(z_l + stateIndex(j)) = d.state_lower[j];
          Eigen::Map<StateVector>(z_u + stateIndex(j)) = d.state_upper[j];
          if (j < n_intervals_) {
            Eigen::Map<InputVector>(z_l + inputIndex(j)) = d.input_lower[j];
            Eigen::Map<InputVector>(z_u + inputIndex(j)) = d.input_upper[j];
          }
        }
        if (init_lambda) {
          if (j < n_intervals_) {
            Eigen::Map<StateVector>(lambda + row(j)) = d.continuity[j];
            lambda[row(j) + kStateSize] = d.track[j];
          } else {
            lambda[row(n_intervals_)] = d.track[j];
          }
        }
      }
    }
    return true;
  }

  bool eval_f(Index, const Number* z, bool, Number& value) override {
    value = ocp_.cost(data_, s0_, trajectoryOf(z));
    return std::isfinite(value);
  }

  bool eval_grad_f(Index n, const Number* z, bool, Number* grad) override {
    std::fill(grad, grad + n, 0.0);
    gradient_x_.resize(n_intervals_ + 1);
    gradient_u_.resize(n_intervals_);
    ocp_.costGradient(data_, s0_, trajectoryOf(z), gradient_x_, gradient_u_);
    for (int j = 0; j <= n_intervals_; ++j) {
      Eigen::Map<StateVector>(grad + stateIndex(j)) = gradient_x_[j];
      if (j < n_intervals_) Eigen::Map<InputVector>(grad + inputIndex(j)) = gradient_u_[j];
    }
    return true;
  }

  bool eval_g(Index, const Number* z, bool new_x, Index, Number* g) override {
    if (!shoot(z, new_x)) return false;
    for (int j = 0; j < n_intervals_; ++j) {
      Eigen::Map<StateVector>(g + row(j)) =
          shots_[j] - Eigen::Map<const StateVector>(z + stateIndex(j + 1));
      g[row(j) + kStateSize] = z[stateIndex(j) + kEy] + z[inputIndex(j) + kSlack];
    }
    g[row(n_intervals_)] =
        z[stateIndex(n_intervals_) + kEy] + z[inputIndex(n_intervals_ - 1) + kSlack];
    return true;
  }

  bool eval_jac_g(Index, const Number* z, bool new_x, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    int k = 0;
    if (values == nullptr) {
      for (int j = 0; j < n_intervals_; ++j) {
        for (int i = 0; i < kStateSize; ++i) {
          for (int c = 0; c < kNodeSize; ++c) {
            rows[k] = kRowsPerInterval * j + i;
            cols[k++] = stateIndex(j) + c;
          }
          rows[k] = kRowsPerInterval * j + i;
          cols[k++] = stateIndex(j + 1) + i;
        }
        rows[k] = kRowsPerInterval * j + kStateSize;
        cols[k++] = stateIndex(j) + kEy;
        rows[k] = kRowsPerInterval * j + kStateSize;
        cols[k++] = inputIndex(j) + kSlack;
      }
      rows[k] = kRowsPerInterval * n_intervals_;
      cols[k++] = stateIndex(n_intervals_) + kEy;
      rows[k] = kRowsPerInterval * n_intervals_;
      cols[k++] = inputIndex(n_intervals_ - 1) + kSlack;
      return true;
    }
    if (!shoot(z, new_x)) return false;
    for (int j = 0; j < n_intervals_; ++j) {
      for (int i = 0; i < kStateSize; ++i) {
        for (int c = 0; c < kStateSize; ++c) values[k++] = a_[j](i, c);
        for (int c = 0; c < kInputSize; ++c) values[k++] = b_[j](i, c);
        values[k++] = -1.0;
      }
      values[k++] = 1.0;
      values[k++] = 1.0;
    }
    values[k++] = 1.0;
    values[k++] = 1.0;
    return true;
  }

  bool eval_h(Index, const Number* z, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* rows, Index* cols, Number* values) override {
    const int last = stateIndex(n_intervals_);
    if (!exact_hessian_) {
      // Gauss-Newton: the cost's Hessian (diagonal, and the uncertainty and rear-grip
      // penalties' J' J on the states), the curvature of each interval's time (the one
      // Gauss-Newton must not drop: h / s_dot, convex in the speed and the source of the
      // cost's pull on it), and a small proximal term on every variable so that Ipopt's
      // steps stay bounded along directions the cost does not see. Per node: the states'
      // lower triangle, then the inputs' diagonal; the last node's states' diagonal.
      if (values == nullptr) {
        Index k = 0;
        for (int j = 0; j < n_intervals_; ++j) {
          for (int r = 0; r < kStateSize; ++r) {
            for (int c = 0; c <= r; ++c) {
              rows[k] = stateIndex(j) + r;
              cols[k++] = stateIndex(j) + c;
            }
          }
          for (int i = 0; i < kInputSize; ++i) {
            rows[k] = cols[k] = inputIndex(j) + i;
            ++k;
          }
        }
        for (int i = 0; i < kStateSize; ++i) {
          rows[k] = cols[k] = last + i;
          ++k;
        }
        return true;
      }
      Index k = 0;
      for (int j = 0; j < n_intervals_; ++j) {
        const Eigen::Map<const StateVector> x(z + stateIndex(j));
        const DiagonalCurvature& diagonal = ocp_.diagonalCurvature(j);
        StateHessian h = StateHessian::Zero();
        h.diagonal() = obj_factor * diagonal.state;
        h.diagonal().array() += regularisation_;
        const Eigen::Matrix4d time = lambda[row(j) + kTime] * ocp_.timeCurvature(s0_, j, x);
        for (int a = 0; a < 4; ++a) {
          for (int b = 0; b < 4; ++b) h(Ocp::kTimeStates[a], Ocp::kTimeStates[b]) += time(a, b);
        }
        h += obj_factor * termCurvature(j, z);
        for (int r = 0; r < kStateSize; ++r) {
          for (int c = 0; c <= r; ++c) values[k++] = h(r, c);
        }
        for (int i = 0; i < kInputSize; ++i) {
          values[k++] = regularisation_ + obj_factor * diagonal.input(i);
        }
      }
      const StateVector& terminal = ocp_.diagonalCurvature(n_intervals_).state;
      for (int i = 0; i < kStateSize; ++i) values[k++] = regularisation_;
      for (int i = 0; i < kStateSize; ++i) {
        if (terminal(i) != 0.0) values[k - kStateSize + i] += obj_factor * terminal(i);
      }
      return true;
    }
    int k = 0;
    if (values == nullptr) {
      for (int j = 0; j < n_intervals_; ++j) {
        for (int r = 0; r < kNodeSize; ++r) {
          for (int c = 0; c <= r; ++c) {
            rows[k] = stateIndex(j) + r;
            cols[k++] = stateIndex(j) + c;
          }
        }
      }
      for (const int i : terminalDiagonalEntries()) {
        rows[k] = cols[k] = last + i;
        ++k;
      }
      return true;
    }
    for (int j = 0; j < n_intervals_; ++j) {
      Eigen::Matrix<double, kNodeSize, kNodeSize> h =
          constraintHessian(j, z, Eigen::Map<const StateVector>(lambda + row(j)));
      // The cost terms' Gauss-Newton curvature (positive semidefinite).
      h.topLeftCorner<kStateSize, kStateSize>() += obj_factor * termCurvature(j, z);
      const DiagonalCurvature& diagonal = ocp_.diagonalCurvature(j);
      for (int r = 0; r < kNodeSize; ++r) {
        for (int c = 0; c <= r; ++c) {
          double value = h(r, c);
          if (r == c) {
            value +=
                obj_factor * (r >= kStateSize ? diagonal.input(r - kStateSize) : diagonal.state(r));
          }
          values[k++] = value;
        }
      }
    }
    const StateVector& terminal = ocp_.diagonalCurvature(n_intervals_).state;
    for (const int i : terminalDiagonalEntries()) values[k++] = obj_factor * terminal(i);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index, const Number* z, const Number* z_l,
                         const Number* z_u, Index, const Number*, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities* quantities) override {
    status_ = status;
    constraint_violation_ =
        quantities != nullptr ? quantities->unscaled_curr_nlp_constraint_violation(Ipopt::NORM_MAX)
                              : std::numeric_limits<double>::infinity();
    cost_ = obj_value;
    OcpSolution& out = solution_;
    out.primal.x.resize(n_intervals_ + 1);
    out.primal.u.resize(n_intervals_);
    OcpDuals& d = out.duals;
    d.continuity.resize(n_intervals_);
    d.track.resize(n_intervals_ + 1);
    d.state_lower.resize(n_intervals_ + 1);
    d.state_upper.resize(n_intervals_ + 1);
    d.input_lower.resize(n_intervals_);
    d.input_upper.resize(n_intervals_);
    bool finite = std::isfinite(obj_value);
    for (int j = 0; j <= n_intervals_; ++j) {
      out.primal.x[j] = Eigen::Map<const StateVector>(z + stateIndex(j));
      d.state_lower[j] = Eigen::Map<const StateVector>(z_l + stateIndex(j));
      d.state_upper[j] = Eigen::Map<const StateVector>(z_u + stateIndex(j));
      finite = finite && out.primal.x[j].allFinite();
      if (j < n_intervals_) {
        out.primal.u[j] = Eigen::Map<const InputVector>(z + inputIndex(j));
        d.input_lower[j] = Eigen::Map<const InputVector>(z_l + inputIndex(j));
        d.input_upper[j] = Eigen::Map<const InputVector>(z_u + inputIndex(j));
        d.continuity[j] = Eigen::Map<const StateVector>(lambda + row(j));
        d.track[j] = lambda[row(j) + kStateSize];
        finite = finite && out.primal.u[j].allFinite();
      } else {
        d.track[j] = lambda[row(n_intervals_)];
      }
    }
    out.has_duals = true;
    finite_ = finite;
  }

  Ipopt::SolverReturn status() const { return status_; }
  bool finite() const { return finite_; }
  double cost() const { return cost_; }
  double constraintViolation() const { return constraint_violation_; }
  const OcpSolution& solution() const { return solution_; }

 private:
  /// The iterate z as a trajectory.
  OcpTrajectory trajectoryOf(const Number* z) const {
    OcpTrajectory t;
    for (int j = 0; j <= n_intervals_; ++j) {
      t.x.emplace_back(Eigen::Map<const StateVector>(z + stateIndex(j)));
      if (j < n_intervals_) t.u.emplace_back(Eigen::Map<const InputVector>(z + inputIndex(j)));
    }
    return t;
  }

  /// The Gauss-Newton curvature of the cost terms without a constant diagonal at node j of
  /// the iterate z.
  StateHessian termCurvature(int j, const Number* z) const {
    StateHessian curvature = StateHessian::Zero();
    const Eigen::Map<const StateVector> x(z + stateIndex(j));
    const InputVector u = Eigen::Map<const InputVector>(z + inputIndex(j));
    ocp_.addNodeCost(data_, s0_, j, x, &u, {nullptr, nullptr, &curvature});
    return curvature;
  }

  /// The terminal node's Hessian entries of the exact Hessian: where the terminal cost
  /// terms have a curvature.
  std::vector<int> terminalDiagonalEntries() const {
    std::vector<int> entries;
    const StateVector& terminal = ocp_.diagonalCurvature(n_intervals_).state;
    for (int i = 0; i < kStateSize; ++i) {
      if (terminal(i) != 0.0) entries.push_back(i);
    }
    return entries;
  }

  /// Fills the shooting cache for the iterate z (if it is new).
  bool shoot(const Number* z, bool new_x) {
    if (new_x || !cached_) {
      for (int j = 0; j < n_intervals_; ++j) {
        shots_[j] = ocp_.shoot(data_, s0_, j, Eigen::Map<const StateVector>(z + stateIndex(j)),
                               Eigen::Map<const InputVector>(z + inputIndex(j)), &a_[j], &b_[j]);
        if (!shots_[j].allFinite() || !a_[j].allFinite() || !b_[j].allFinite()) return false;
      }
      cached_ = true;
    }
    return true;
  }

  /// d^2 (lambda^T F_j) / d(x_j, u_j)^2 by central differences of the analytic Jacobians.
  Eigen::Matrix<double, kNodeSize, kNodeSize> constraintHessian(
      int j, const Number* z, const Eigen::Ref<const StateVector>& lambda) const {
    Eigen::Matrix<double, kNodeSize, 1> point =
        Eigen::Map<const Eigen::Matrix<double, kNodeSize, 1>>(z + stateIndex(j));
    auto gradient = [&](const Eigen::Matrix<double, kNodeSize, 1>& p) {
      StateJacobian a;
      InputJacobian b;
      ocp_.shoot(data_, s0_, j, p.head<kStateSize>(), p.tail<kInputSize>(), &a, &b);
      Eigen::Matrix<double, kNodeSize, 1> g;
      g << a.transpose() * lambda, b.transpose() * lambda;
      return g;
    };
    Eigen::Matrix<double, kNodeSize, kNodeSize> h =
        Eigen::Matrix<double, kNodeSize, kNodeSize>::Zero();
    for (int c = 0; c < kNodeSize; ++c) {
      // The shooting map is affine in the time state and does not see the slack.
      if (c == kTime || c == kStateSize + kSlack) continue;
      const double step = 1e-5 * std::max(1.0, std::abs(point(c)));
      Eigen::Matrix<double, kNodeSize, 1> plus = point, minus = point;
      plus(c) += step;
      minus(c) -= step;
      h.col(c) = (gradient(plus) - gradient(minus)) / (2.0 * step);
    }
    return 0.5 * (h + h.transpose());
  }

  const Ocp& ocp_;
  const OcpData& data_;
  double s0_;
  StateVector x0_;
  const OcpSolution* warm_;
  bool exact_hessian_;
  double regularisation_;
  int n_intervals_;
  std::vector<StateVector> shots_;
  std::vector<StateJacobian> a_;
  std::vector<InputJacobian> b_;
  bool cached_ = false;
  std::vector<StateVector> gradient_x_;  ///< eval_grad_f's scratch, per node
  std::vector<InputVector> gradient_u_;

  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  bool finite_ = false;
  double cost_ = 0.0;
  double constraint_violation_ = std::numeric_limits<double>::infinity();
  OcpSolution solution_;
};

SolveStatus statusOf(Ipopt::SolverReturn status) {
  switch (status) {
    case Ipopt::SUCCESS:
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return SolveStatus::kSolved;
    case Ipopt::MAXITER_EXCEEDED:
      return SolveStatus::kIterationLimit;
    case Ipopt::CPUTIME_EXCEEDED:
      return SolveStatus::kTimeLimit;
    case Ipopt::LOCAL_INFEASIBILITY:
      return SolveStatus::kInfeasible;
    default:
      return SolveStatus::kFailed;
  }
}

}  // namespace

void validateIpoptSolverSettings(const IpoptSolverSettings& s, const std::string& source) {
  checkRanges(s, source);
}

struct IpoptOcpSolver::Impl {
  explicit Impl(const IpoptSolverSettings& s) : settings(s), app(makeIpoptApplication()) {
    validateIpoptSolverSettings(settings, "Ipopt settings");
  }
  IpoptSolverSettings settings;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  /// One Ipopt run with the given Hessian and caps.
  SolveResult run(const Ocp& ocp, const OcpData& data, double s0, const StateVector& x0,
                  const OcpSolution* warm_start, IpoptHessian hessian, int max_iterations,
                  double max_seconds);
};

IpoptOcpSolver::IpoptOcpSolver(const IpoptSolverSettings& settings)
    : impl_(std::make_unique<Impl>(settings)) {
  if (Ipopt::IsNull(impl_->app)) throw std::runtime_error("Ipopt failed to initialise");
  const Ipopt::SmartPtr<Ipopt::OptionsList> options = impl_->app->Options();
  options->SetNumericValue("tol", settings.tolerance);
  options->SetNumericValue("constr_viol_tol", settings.constraint_tolerance);
  options->SetIntegerValue("max_iter", settings.max_iterations);
  options->SetNumericValue("max_cpu_time", settings.max_seconds);
  options->SetStringValue("mu_strategy", std::string(enumName(settings.mu_strategy)));
  options->SetStringValue("mehrotra_algorithm", settings.mehrotra ? "yes" : "no");
  options->SetIntegerValue("mumps_mem_percent", settings.mumps_mem_percent);
  options->SetStringValue("hessian_approximation", "exact");
}

IpoptOcpSolver::~IpoptOcpSolver() = default;

SolveResult IpoptOcpSolver::solve(const Ocp& ocp, const OcpData& data, double s0,
                                  const StateVector& x0, const OcpSolution* warm_start) {
  const IpoptSolverSettings& settings = impl_->settings;
  SolveResult result = impl_->run(ocp, data, s0, x0, warm_start, settings.hessian,
                                  settings.max_iterations, settings.max_seconds);
  // The rescue gets what is left of the time cap (a deployed controller's cap is its deadline).
  const double left = settings.max_seconds - result.solve_seconds;
  if (result.status != SolveStatus::kSolved && settings.hessian != IpoptHessian::kExact &&
      settings.exact_rescue && left > 0.0 && result.status != SolveStatus::kTimeLimit) {
    // Gauss-Newton stalls where the multipliers times the dynamics' curvature matter: start
    // again from where it stopped with the exact Hessian.
    const bool resume = result.solution.has_duals && result.status != SolveStatus::kFailed;
    const OcpSolution from = resume ? result.solution : OcpSolution{};
    SolveResult rescue = impl_->run(ocp, data, s0, x0, resume ? &from : warm_start,
                                    IpoptHessian::kExact, settings.rescue_max_iterations, left);
    rescue.iterations += result.iterations;
    rescue.solve_seconds += result.solve_seconds;
    rescue.rescued = true;
    rescue.feedback_seconds = rescue.solve_seconds;
    return rescue;
  }
  result.feedback_seconds = result.solve_seconds;  // every part of it needs the measurement
  return result;
}

SolveResult IpoptOcpSolver::Impl::run(const Ocp& ocp, const OcpData& data, double s0,
                                      const StateVector& x0, const OcpSolution* warm_start,
                                      IpoptHessian hessian, int max_iterations,
                                      double max_seconds) {
  const Ipopt::SmartPtr<Ipopt::OptionsList> options = app->Options();
  const bool warm = warm_start != nullptr && warm_start->has_duals;
  options->SetStringValue("warm_start_init_point", warm ? "yes" : "no");
  options->SetIntegerValue("max_iter", max_iterations);
  options->SetNumericValue("max_cpu_time", max_seconds);
  if (warm) {
    options->SetNumericValue("mu_init", settings.warm_mu_init);
    options->SetNumericValue("warm_start_bound_push", 1e-6);
    options->SetNumericValue("warm_start_mult_bound_push", 1e-6);
    options->SetNumericValue("warm_start_slack_bound_push", 1e-6);
  } else {
    options->SetNumericValue("mu_init", 0.1);
  }
  auto* nlp = new OcpNlp(ocp, data, s0, x0, warm_start, hessian == IpoptHessian::kExact,
                         settings.gauss_newton_regularisation);
  const Ipopt::SmartPtr<Ipopt::TNLP> owner(nlp);  // Ipopt's intrusive count frees it
  const auto begin = std::chrono::steady_clock::now();
  const Ipopt::ApplicationReturnStatus code = app->OptimizeTNLP(owner);
  SolveResult result;
  result.solve_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  if (Ipopt::IsValid(app->Statistics())) result.iterations = app->Statistics()->IterationCount();
  result.status = statusOf(nlp->status());
  if (code == Ipopt::Invalid_Number_Detected || !nlp->finite()) {
    result.status = SolveStatus::kFailed;
  }
  result.solution = nlp->solution();
  result.cost = nlp->cost();
  result.constraint_violation = nlp->constraintViolation();
  return result;
}

}  // namespace kart
