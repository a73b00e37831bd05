#include "controller/rti_solver.h"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/config.h"
#include "common/input_error.h"

namespace kart {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point begin) {
  return std::chrono::duration<double>(Clock::now() - begin).count();
}

SolveStatus statusOf(QpStatus status) {
  switch (status) {
    case QpStatus::kSolved:
      return SolveStatus::kSolved;
    case QpStatus::kIterationLimit:
      return SolveStatus::kIterationLimit;
    case QpStatus::kInfeasible:
      return SolveStatus::kInfeasible;
    case QpStatus::kNonConvex:
    case QpStatus::kFailed:
      return SolveStatus::kFailed;
  }
  return SolveStatus::kFailed;
}

/// The nearest positive semidefinite matrix (negative eigenvalues set to 0).
Eigen::Matrix4d positivePart(const Eigen::Matrix4d& m) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(m);
  return eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).asDiagonal() *
         eigen.eigenvectors().transpose();
}

}  // namespace

void validateRtiSolverSettings(const RtiSolverSettings& s, const std::string& source) {
  checkRanges(s, source);
}

struct RtiOcpSolver::Impl {
  explicit Impl(const RtiSolverSettings& s) : settings(s) {
    validateRtiSolverSettings(settings, "RTI settings");
  }

  /// Sizes every buffer for N intervals (allocates only when N changes).
  void size(int n) {
    if (qp && qp->stages() == n) return;
    StructuredQpSettings qp_settings;
    qp_settings.max_iterations = settings.qp_max_iterations;
    qp_settings.tolerance = settings.qp_tolerance;
    if (!settings.qp_polish) qp_settings.polish_penalty = 0.0;
    qp = std::make_unique<OcpQpSolver>(n, qp_settings);
    for (OcpTrajectory* t : {&point, &trial, &result.solution.primal}) {
      t->x.assign(static_cast<std::size_t>(n) + 1, StateVector::Zero());
      t->u.assign(static_cast<std::size_t>(n), InputVector::Zero());
    }
    defects.assign(static_cast<std::size_t>(n), StateVector::Zero());
    shots.assign(static_cast<std::size_t>(n), StateVector::Zero());
    gradient_x.assign(static_cast<std::size_t>(n) + 1, StateVector::Zero());
    gradient_u.assign(static_cast<std::size_t>(n), InputVector::Zero());
  }

  /// Shoots every interval of `z` with sensitivities, into `shots` and the QP stages' A, B;
  /// false if anything is not finite.
  bool shootWithSensitivities(const OcpTrajectory& z);
  /// The QP of the OCP linearised at `point` (shooting it unless `point_shot`).
  bool linearise();
  /// f(z) + mu sum |F_j(x_j, u_j) - x_{j+1}|_1 of a trajectory (NaN if shooting fails),
  /// f(z) into `cost`, the F_j into `shots`, and with `sensitivities` their A, B into the
  /// QP stages.
  double merit(const OcpTrajectory& z, double mu, bool sensitivities, double& cost);
  /// The step from `point` to the QP's solution taken with an l1-merit line search; false
  /// if no step length decreases the merit. With `linearise_full`, the full step's trial is
  /// shot with sensitivities for the next linearisation (else rti.qp() stays the QP solved).
  bool lineSearchStep(bool linearise_full);
  /// x0 as the point's node 0 (a warm start's is the last plan's), with interval 0's defect
  /// shot again: the line search then compares points of the problem the QP solved.
  void embedInitialState(const StateVector& x0);
  /// The prepared QP solved from x_0 = x0 into `result` (its cost left to the caller).
  void solveQp(const StateVector& x0);
  /// The largest component of the QP's step.
  double stepNorm() const;
  /// The largest component of the shooting defects F_j(x_j, u_j) - x_{j+1} at `point`
  /// after lineSearchStep() accepted it (from the shots its merit took).
  double largestDefect() const;

  RtiSolverSettings settings;
  std::unique_ptr<OcpSolver> rescue;  ///< solves again what the SQP failed (may be null)
  std::unique_ptr<OcpQpSolver> qp;
  const Ocp* ocp = nullptr;
  const OcpData* data = nullptr;  ///< ocp's data of the solve at hand
  double s0 = 0.0;
  OcpTrajectory point;  ///< the linearisation point
  OcpTrajectory trial;  ///< line-search trials
  std::vector<StateVector> defects;
  std::vector<StateVector> shots;  ///< F_j of the last shooting with sensitivities
  /// Whether `shots` and the stages' A, B are already `point`'s: a full line-search step
  /// shoots its trial with sensitivities, and the next linearisation reuses them.
  bool point_shot = false;
  std::vector<StateVector> gradient_x;  ///< the cost's gradient at the point
  std::vector<InputVector> gradient_u;
  /// The point's cost, NaN until known: the line search that moved it there computed it.
  double point_cost = std::numeric_limits<double>::quiet_NaN();
  double merit_penalty = 1.0;
  SolveResult result;
  /// A result the solver hands out by reference other than `result`: a rescue's, or the
  /// whole solve of a solvePrepared() that had nothing prepared.
  SolveResult held;
  /// The warm start prepareSolve() linearised around (null: none, or prepared since).
  const OcpSolution* prepared_for = nullptr;
  /// Whether refinePrepared() may go on from the last solvePrepared(), and from which x0.
  bool refinable = false;
  StateVector refine_x0 = StateVector::Zero();
  /// Whether `ocp` has per-interval models (the local GPs), whose settings are their own.
  bool perIntervalModels() const { return ocp->hasIntervalModels(); }
  /// SQP iterations a warm solve of `ocp` takes at most, and of them a prepared solve's
  /// after the measurement.
  int warmCap() const;
  int feedbackQps() const;
  /// Further SQP iterations after the first QP, up to `cap` QPs in all (their QP
  /// iterations added to `qp_iterations`); returns the QPs solved in all.
  int iterateFurther(const StateVector& x0, bool warm, int cap, int& qp_iterations);
};

bool RtiOcpSolver::Impl::shootWithSensitivities(const OcpTrajectory& z) {
  for (int j = 0; j < ocp->intervals(); ++j) {
    LqStage<kStateSize, kInputSize>& stage = qp->qp().stage(j);
    shots[j] = ocp->shoot(*data, s0, j, z.x[j], z.u[j], &stage.a, &stage.b);
    if (!shots[j].allFinite() || !stage.a.allFinite() || !stage.b.allFinite()) return false;
  }
  return true;
}

bool RtiOcpSolver::Impl::linearise() {
  const Ocp& o = *ocp;
  const int n = o.intervals();
  const double rho = settings.regularisation;
  if (!point_shot && !shootWithSensitivities(point)) return false;
  point_shot = false;
  const OcpWeights& w = o.settings().weights;
  // The time row's multiplier at a stationary point: d(w_t t_N^2 / 2) / d t_N, the same on
  // every interval (time only adds up).
  const double time_multiplier = w.terminal_time * std::max(0.0, point.x.back()(kTime));
  const Box<kStateSize>& xb = o.stateBounds();
  const Box<kInputSize>& ub = o.inputBounds();
  qp->setStateBounds(xb.lower, xb.upper);
  qp->setInputBounds(ub.lower, ub.upper);
  double worst_defect = 0.0;
  for (int j = 0; j < n; ++j) {
    const StateVector& x = point.x[j];
    const InputVector& u = point.u[j];
    LqStage<kStateSize, kInputSize>& stage = qp->qp().stage(j);
    const StateVector& shot = shots[j];
    defects[j] = shot - point.x[j + 1];
    worst_defect = std::max(worst_defect, defects[j].lpNorm<Eigen::Infinity>());
    stage.offset = shot - stage.a * x - stage.b * u;
    qp->setStartState(j + 1, point.x[j + 1]);
    qp->setStartInput(j, u);
    const DiagonalCurvature& diagonal = o.diagonalCurvature(j);
    stage.q_xx.setZero();
    stage.q_xx.diagonal() = diagonal.state.array() + rho;
    const Eigen::Matrix4d time = positivePart(time_multiplier * o.timeCurvature(s0, j, x));
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        stage.q_xx(Ocp::kTimeStates[a], Ocp::kTimeStates[b]) += time(a, b);
      }
    }
    // Every cost term once: its gradient, and the Gauss-Newton curvature of the terms
    // without a constant diagonal.
    gradient_x[j].setZero();
    gradient_u[j].setZero();
    o.addNodeCost(*data, s0, j, x, &u, {&gradient_x[j], &gradient_u[j], &stage.q_xx});
    stage.r_uu.setZero();
    stage.r_uu.diagonal() = diagonal.input.array() + rho;
    stage.s_ux.setZero();
    // q = grad f(point) - H point: the QP in absolute variables.
    stage.q_x = gradient_x[j] - stage.q_xx * x;
    stage.r_u = gradient_u[j] - stage.r_uu * u;
    // The track row e_y_j + eta_j; the terminal one e_y_N + eta_{N-1} through x_N's
    // linearised dynamics.
    OcpQpSolver::Constraints& rows = qp->constraints(j);
    rows.c.setZero();
    rows.d.setZero();
    rows.c(0, kEy) = 1.0;
    rows.d(0, kSlack) = 1.0;
    const auto [lower, upper] = o.trackBounds(s0 + o.nodeOffset(j));
    rows.lower(0) = lower;
    rows.upper(0) = upper;
    if (j == n - 1) {
      const auto [end_lower, end_upper] = o.trackBounds(s0 + o.nodeOffset(n));
      rows.c.row(1) = stage.a.row(kEy);
      rows.d.row(1) = stage.b.row(kEy);
      rows.d(1, kSlack) += 1.0;
      rows.lower(1) = end_lower - stage.offset(kEy);
      rows.upper(1) = end_upper - stage.offset(kEy);
    } else {
      rows.lower(1) = -1e20;
      rows.upper(1) = 1e20;
    }
  }
  OcpQpSolver::Constraints& terminal_rows = qp->constraints(n);
  terminal_rows.lower.setConstant(-1e20);
  terminal_rows.upper.setConstant(1e20);
  const StateVector& x_end = point.x[n];
  Eigen::Matrix<double, kStateSize, kStateSize>& h = qp->qp().terminalHessian();
  h.setZero();
  h.diagonal() = o.diagonalCurvature(n).state.array() + rho;
  gradient_x[n].setZero();
  o.addNodeCost(*data, s0, n, x_end, nullptr, {&gradient_x[n], nullptr, nullptr});
  qp->qp().terminalGradient() = gradient_x[n] - h * x_end;
  result.constraint_violation = worst_defect;
  return true;
}

double RtiOcpSolver::Impl::merit(const OcpTrajectory& z, double mu, bool sensitivities,
                                 double& cost) {
  cost = std::numeric_limits<double>::quiet_NaN();
  if (sensitivities) {
    if (!shootWithSensitivities(z)) return cost;
  } else {
    for (int j = 0; j < ocp->intervals(); ++j) shots[j] = ocp->shoot(*data, s0, j, z.x[j], z.u[j]);
  }
  double infeasibility = 0.0;
  for (int j = 0; j < ocp->intervals(); ++j) infeasibility += (shots[j] - z.x[j + 1]).lpNorm<1>();
  cost = ocp->cost(*data, s0, z);
  return cost + mu * infeasibility;
}

void RtiOcpSolver::Impl::embedInitialState(const StateVector& x0) {
  point.x[0] = x0;
  point_cost = std::numeric_limits<double>::quiet_NaN();  // node 0 has a stage cost
  defects[0] = ocp->shoot(*data, s0, 0, x0, point.u[0]) - point.x[1];
}

double RtiOcpSolver::Impl::largestDefect() const {
  double worst = 0.0;
  for (int j = 0; j < ocp->intervals(); ++j) {
    worst = std::max(worst, (shots[j] - point.x[j + 1]).lpNorm<Eigen::Infinity>());
  }
  return worst;
}

double RtiOcpSolver::Impl::stepNorm() const {
  double worst = 0.0;
  for (int j = 0; j <= ocp->intervals(); ++j) {
    worst = std::max(worst, (qp->x(j) - point.x[j]).lpNorm<Eigen::Infinity>());
    if (j < ocp->intervals()) {
      worst = std::max(worst, (qp->u(j) - point.u[j]).lpNorm<Eigen::Infinity>());
    }
  }
  return worst;
}

bool RtiOcpSolver::Impl::lineSearchStep(bool linearise_full) {
  const int n = ocp->intervals();
  double largest_multiplier = 0.0;
  for (int j = 1; j <= n; ++j) {
    largest_multiplier =
        std::max(largest_multiplier, qp->dynamicsMultiplier(j).lpNorm<Eigen::Infinity>());
  }
  merit_penalty = std::max(merit_penalty, 1.1 * largest_multiplier);
  // The merit's directional derivative along the step: the cost's, minus the penalty times
  // the defects the linearised dynamics remove.
  double slope = gradient_x[n].dot(qp->x(n) - point.x[n]), infeasibility = 0.0;
  for (int j = 0; j < n; ++j) {
    slope += gradient_u[j].dot(qp->u(j) - point.u[j]) + gradient_x[j].dot(qp->x(j) - point.x[j]);
    infeasibility += defects[j].lpNorm<1>();
  }
  slope -= merit_penalty * infeasibility;
  if (!std::isfinite(point_cost)) point_cost = ocp->cost(*data, s0, point);
  const double start = point_cost + merit_penalty * infeasibility;
  constexpr int kHalvings = 10;  // the step length down to 1/1024
  double alpha = 1.0;
  for (int halving = 0; halving < kHalvings; ++halving, alpha *= 0.5) {
    for (int j = 0; j <= n; ++j) {
      trial.x[j] = point.x[j] + alpha * (qp->x(j) - point.x[j]);
      if (j < n) trial.u[j] = point.u[j] + alpha * (qp->u(j) - point.u[j]);
    }
    // The full step's trial is shot with sensitivities: it is usually taken, and then its
    // linearisation needs no second shooting (the QP's solution, read above, is kept apart
    // from the stages' matrices this overwrites).
    const bool full = halving == 0 && linearise_full;
    double trial_cost = 0.0;
    const double value = merit(trial, merit_penalty, full, trial_cost);
    if (std::isfinite(value) && (slope >= 0.0 || value <= start + 1e-4 * alpha * slope)) {
      std::swap(point, trial);
      point_shot = full;
      point_cost = trial_cost;
      return true;
    }
  }
  return false;
}

RtiOcpSolver::RtiOcpSolver(const RtiSolverSettings& settings, std::unique_ptr<OcpSolver> rescue)
    : impl_(std::make_unique<Impl>(settings)) {
  impl_->rescue = std::move(rescue);
}

RtiOcpSolver::~RtiOcpSolver() = default;

OcpQpSolver& RtiOcpSolver::qp() {
  if (!impl_->qp) throw std::logic_error("RTI: no QP prepared yet");
  return *impl_->qp;
}

const RtiSolverSettings& RtiOcpSolver::settings() const { return impl_->settings; }

void RtiOcpSolver::reserve(const Ocp& ocp) { impl_->size(ocp.intervals()); }

bool RtiOcpSolver::prepare(const Ocp& ocp, const OcpData& data, double s0,
                           const OcpTrajectory& guess) {
  if (data.owner() != &ocp) throw std::invalid_argument("RTI: data of another OCP");
  const int n = ocp.intervals();
  if (static_cast<int>(guess.x.size()) != n + 1 || static_cast<int>(guess.u.size()) != n) {
    throw std::invalid_argument("RTI: the guess does not have the OCP's node count");
  }
  Impl& m = *impl_;
  m.prepared_for = nullptr;
  m.refinable = false;
  m.size(n);
  m.ocp = &ocp;
  m.data = &data;
  m.s0 = s0;
  for (int j = 0; j <= n; ++j) {
    m.point.x[j] = guess.x[j];
    if (j < n) m.point.u[j] = guess.u[j];
  }
  m.point_shot = false;
  m.point_cost = std::numeric_limits<double>::quiet_NaN();
  return m.linearise();
}

const SolveResult& RtiOcpSolver::feedback(const StateVector& x0) {
  Impl& m = *impl_;
  if (m.ocp == nullptr) throw std::logic_error("RTI: feedback() before prepare()");
  m.solveQp(x0);
  m.result.cost = m.ocp->cost(*m.data, m.s0, m.result.solution.primal);
  return m.result;
}

void RtiOcpSolver::Impl::solveQp(const StateVector& x0) {
  Impl& m = *this;
  const Clock::time_point begin = Clock::now();
  SolveResult& r = m.result;
  const QpStatus status = m.qp->solve(x0);
  r.status = statusOf(status);
  r.iterations = 1;
  r.qp_iterations = m.qp->iterations();
  const int n = m.ocp->intervals();
  for (int j = 0; j <= n; ++j) {
    r.solution.primal.x[j] = m.qp->x(j);
    if (j < n) r.solution.primal.u[j] = m.qp->u(j);
  }
  r.solution.has_duals = false;
  r.constraint_violation = m.qp->primalResidual();
  r.rescued = false;
  r.feedback_seconds = secondsSince(begin);
  r.solve_seconds = r.feedback_seconds;
}

SolveResult RtiOcpSolver::solve(const Ocp& ocp, const OcpData& data, double s0,
                                const StateVector& x0, const OcpSolution* warm_start) {
  const Clock::time_point begin = Clock::now();
  const bool warm = warm_start != nullptr;
  OcpTrajectory cold;
  if (!warm) cold = ocp.coldStart(x0);
  if (!prepare(ocp, data, s0, warm ? warm_start->primal : cold)) {
    SolveResult failed;
    failed.status = SolveStatus::kFailed;
    failed.solve_seconds = secondsSince(begin);
    return failed;
  }
  return iterate(ocp, data, s0, x0, warm_start, begin, 0);
}

bool RtiOcpSolver::prepareSolve(const Ocp& ocp, const OcpData& data, double s0,
                                const OcpSolution& warm_start) {
  if (!prepare(ocp, data, s0, warm_start.primal)) return false;
  impl_->prepared_for = &warm_start;
  return true;
}

const SolveResult& RtiOcpSolver::solvePrepared(const Ocp& ocp, const OcpData& data, double s0,
                                               const StateVector& x0,
                                               const OcpSolution& warm_start) {
  Impl& m = *impl_;
  m.refinable = false;
  if (m.prepared_for != &warm_start || m.ocp != &ocp || m.data != &data || m.s0 != s0) {
    m.held = solve(ocp, data, s0, x0, &warm_start);
    return m.held;
  }
  m.prepared_for = nullptr;
  // The feedback is its first QPs; the further iterations wait for refinePrepared().
  const SolveResult& out = iterate(ocp, data, s0, x0, &warm_start, Clock::now(), m.feedbackQps());
  m.refinable = !out.rescued && out.status == SolveStatus::kSolved;
  m.refine_x0 = x0;
  return out;
}

int RtiOcpSolver::refinePrepared(const Ocp& ocp, const OcpData& data, double s0,
                                 OcpSolution& solution) {
  Impl& m = *impl_;
  if (!m.refinable || m.ocp != &ocp || m.data != &data || m.s0 != s0) return 0;
  m.refinable = false;
  int qp_iterations = 0;
  const int further =
      m.iterateFurther(m.refine_x0, true, m.warmCap() - m.feedbackQps() + 1, qp_iterations) - 1;
  if (further > 0 && m.result.status == SolveStatus::kSolved) {
    solution.primal = m.result.solution.primal;  // same sizes: no allocation
    solution.has_duals = false;
  }
  return further;
}

int RtiOcpSolver::Impl::warmCap() const {
  return perIntervalModels() ? settings.interval_model_iterations : settings.iterations;
}

int RtiOcpSolver::Impl::feedbackQps() const {
  return perIntervalModels() ? settings.interval_model_feedback_qps : settings.feedback_qps;
}

int RtiOcpSolver::Impl::iterateFurther(const StateVector& x0, bool warm, int cap,
                                       int& qp_iterations) {
  Impl& m = *this;
  const double defect_tolerance = perIntervalModels() ? m.settings.interval_model_defect_tolerance
                                                      : m.settings.defect_tolerance;
  // Further SQP iterations, each a merit line search along the QP's step. A warm start's
  // node 0 is the last plan's: x0 is embedded first. (A full first step, as before, let
  // the LbNMPC reach an iterate whose tail had turned across the track, s_dot -> 0, and a
  // sensitivity of 1e11 made the next QP fail: one Ipopt rescue in three laps, measured.)
  int iterations = 1;
  bool first = true;
  while (iterations < cap && m.result.status == SolveStatus::kSolved &&
         m.stepNorm() > m.settings.step_tolerance) {
    // The first step of a warm solve may be its last (defect_tolerance): its trial is then
    // shot without sensitivities, which the next linearisation pays only if there is one.
    const bool may_stop = first && warm && defect_tolerance > 0.0;
    if (first && warm) m.embedInitialState(x0);
    if (!m.lineSearchStep(!may_stop)) break;
    if (may_stop && m.largestDefect() < defect_tolerance) {
      break;  // the QP's linearisation held over its step: a second QP would change little
    }
    first = false;
    if (!m.linearise()) break;
    m.solveQp(x0);
    ++iterations;
    qp_iterations += m.result.qp_iterations;
  }
  return iterations;
}

const SolveResult& RtiOcpSolver::iterate(const Ocp& ocp, const OcpData& data, double s0,
                                         const StateVector& x0, const OcpSolution* warm_start,
                                         std::chrono::steady_clock::time_point begin, int cap) {
  Impl& m = *impl_;
  const bool warm = warm_start != nullptr;
  m.merit_penalty = 1.0;
  const Clock::time_point measured = Clock::now();  // from here on all needs x0
  m.solveQp(x0);
  int qp_iterations = m.result.qp_iterations;
  if (cap == 0) cap = warm ? m.warmCap() : m.settings.cold_iterations;
  const int iterations = m.iterateFurther(x0, warm, cap, qp_iterations);
  // A QP stopped at its iteration cap is feasible to sqrt(qp_tolerance) (else it says
  // infeasible): an interior point whose optimality is unproven, for the caller to judge
  // (the NMPC uses it if feasible), not a failure to rescue.
  const bool failed =
      m.result.status != SolveStatus::kSolved && m.result.status != SolveStatus::kIterationLimit;
  if (failed && m.settings.rescue && m.rescue) {
    m.held = m.rescue->solve(ocp, data, s0, x0, warm_start);
    m.held.iterations += iterations;
    m.held.rescued = true;
    m.held.solve_seconds = secondsSince(begin);
    m.held.feedback_seconds = secondsSince(measured);
    return m.held;
  }
  SolveResult& out = m.result;  // in place: the next QP overwrites it
  out.cost = ocp.cost(data, s0, out.solution.primal);
  out.iterations = iterations;
  out.qp_iterations = qp_iterations;
  out.feedback_seconds = secondsSince(measured);
  out.solve_seconds = secondsSince(begin);
  return out;
}

}  // namespace kart
