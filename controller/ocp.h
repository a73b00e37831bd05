#pragma once
// The optimal control problem of the paper (docs/method.md, step 6), in space: multiple shooting
// over a horizon of N = 80 base steps of 0.3 m reduced to the 33 intervals of the
// non-uniform grid G, RK4 shooting, least-squares cost on the command rates and the slack
// plus a terminal cost on time and on the reference line, bounds on states and inputs, and
// the soft track constraint e_y + eta in [e_y_lb, e_y_ub].
//
// The NLP's variables are stacked node by node, z = [x_0, u_0, x_1, u_1, ..., u_{N-1}, x_N],
// and its constraints interval by interval, [F(x_j, u_j) - x_{j+1}; e_y_j + eta_j] for
// j < N, then e_y_N + eta_{N-1}: so every solver's duals are per node too.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "controller/cost_term.h"
#include "controller/costs/uncertainty.h"
#include "controller/ocp_settings.h"
#include "models/kart_params.h"
#include "models/spatial_dynamics.h"
#include "tracks/reference_line.h"

namespace kart {

/// A trajectory on the OCP's nodes: N + 1 states and N inputs.
struct OcpTrajectory {
  std::vector<StateVector> x;
  std::vector<InputVector> u;
};

/// The per-solve state of an IntervalModels (e.g. each node's neighbour sets), made by its
/// createData().
class IntervalModelsData {
 public:
  virtual ~IntervalModelsData() = default;
};

/// Acceleration models that differ from shooting interval to shooting interval and follow
/// the predicted trajectory: the LbNMPC's local GPs, one neighbour set per node. The models
/// themselves (the GP's data) are this object; what follows the trajectory lives in the
/// data it makes (createData()), which an OcpData holds and Ocp::prepare() adapts.
class IntervalModels {
 public:
  virtual ~IntervalModels() = default;
  /// Per-solve state for `intervals` intervals, sized so that prepare() allocates nothing.
  virtual std::unique_ptr<IntervalModelsData> createData(int intervals) const = 0;
  /// The model of interval j (node j to node j + 1), j = 0..N-1, in `data` (made by this
  /// createData()). Immutable between two prepare() calls on `data`, and safe to evaluate
  /// from several threads then.
  virtual const AccelerationModel& intervalModel(const IntervalModelsData& data, int j) const = 0;
  /// Adapts `data` to `guess`, the initial guess of the coming solve (the previous plan
  /// shifted, or the cold start): for node j the model is chosen around guess.x[j].
  virtual void prepare(const OcpTrajectory& guess, IntervalModelsData& data) const = 0;
  /// Whether the models have an uncertainty (AccelerationModel::hasUncertainty).
  virtual bool hasUncertainty() const = 0;
};

/// A bound on the planned speed that may change from one solve to the next: a model that
/// learns while it drives lets the plan go only as fast as the data it holds.
class SpeedLimit {
 public:
  virtual ~SpeedLimit() = default;
  /// The highest vx a plan may reach at the coming solve [m/s].
  virtual double vxMax() const = 0;
};

class Ocp;
class RearGripEstimate;

/// The per-solve data of an Ocp (as MuJoCo's mjData to its mjModel, Crocoddyl's
/// createData(), Drake's Context): what the coming solve adapts to its initial guess, the
/// RK4 steps of every interval and the interval models' state. Made once by
/// Ocp::createData(); Ocp::prepare() adapts it without allocating. Each solver in flight
/// needs its own (the NMPC and its backup each hold one).
class OcpData {
 public:
  /// RK4 steps in interval j.
  int integrationSteps(int j) const { return steps_[static_cast<std::size_t>(j)]; }
  /// The interval models' state, or null for an OCP without them.
  const IntervalModelsData* intervalModelsData() const { return intervals_.get(); }
  /// Which Ocp made it (an OCP refuses another's data).
  const Ocp* owner() const { return owner_; }

 private:
  friend class Ocp;
  const Ocp* owner_ = nullptr;
  std::vector<int> steps_;
  std::unique_ptr<IntervalModelsData> intervals_;
};

/// Lower and upper bounds of one vector.
template <int Size>
struct Box {
  Eigen::Matrix<double, Size, 1> lower, upper;
};

/// What an OCP plans with besides its settings, dynamics, line and kart: each optional.
struct OcpOptions {
  /// Interval j is shot with interval_models->intervalModel(data, j) instead of the
  /// dynamics' model (must outlive the OCP).
  const IntervalModels* interval_models = nullptr;
  /// The cost on the models' uncertainty (none by default).
  UncertaintyPenalty penalty{};
  /// The bound on vx is the lower of settings.bounds.vx_max and speed_limit->vxMax() at
  /// each stateBounds(), but not below 2 vx_min (a plan keeps room above its floor). Must
  /// outlive the OCP.
  const SpeedLimit* speed_limit = nullptr;
  /// The rear-grip penalty counts its share() of the rear grip at each evaluation, else all
  /// of it. Must outlive the OCP, and be on the OCP's kart.
  const RearGripEstimate* rear_grip = nullptr;
  /// More cost terms, after the standard ones (controller/costs/cost_terms.h).
  std::vector<std::shared_ptr<const CostTerm>> extra_cost_terms{};
};

/// The OCP of one track, one model and one set of settings: the problem (grid, dynamics,
/// bounds, the list of cost terms, reference line, models). Immutable and cheap to query but
/// for what its models learn (their data and speed limit); what a solve adapts lives in its
/// OcpData.
class Ocp {
 public:
  /// Holds references to `dynamics` and `reference` (which must outlive it). Throws
  /// std::invalid_argument for a penalty with a negative weight or a non-positive scale,
  /// or a terminal cost term without a constant diagonal.
  Ocp(const OcpSettings& settings, const SpatialDynamics& dynamics, const ReferenceLine& reference,
      const KartParams& params, OcpOptions options = {});

  const OcpSettings& settings() const { return settings_; }
  const SpatialDynamics& dynamics() const { return dynamics_; }
  const ReferenceLine& reference() const { return reference_; }
  const Track& track() const { return dynamics_.track(); }
  /// Whether the intervals have models of their own (else all use dynamics().model()).
  bool hasIntervalModels() const { return interval_models_ != nullptr; }
  /// The model interval j is shot with in `data`.
  const AccelerationModel& intervalModel(const OcpData& data, int j) const;

  /// Data for this OCP's solves, unprepared: steps of at most rk4_step_m everywhere, and
  /// interval models that need a prepare() before they are evaluated. Allocates; prepare()
  /// then does not.
  OcpData createData() const;
  /// Adapts `data` to `guess`, the initial guess of the coming solve (the previous plan
  /// shifted, or the cold start): the integration steps to its speeds (see
  /// rk4_step_per_speed_squared), and the interval models to its states. The NMPC calls it
  /// before every solve. Throws std::invalid_argument for another OCP's data.
  void prepare(OcpData& data, const OcpTrajectory& guess) const;

  /// Number of shooting intervals N.
  int intervals() const { return static_cast<int>(lengths_.size()); }
  /// Node j's distance from the start of the horizon [m] (j = 0..N).
  double nodeOffset(int j) const { return offsets_[j]; }
  /// Interval j's length [m].
  double intervalLength(int j) const { return lengths_[j]; }
  /// The horizon's length [m].
  double horizon() const { return offsets_.back(); }

  /// Bounds on the state at node j >= 1 (node 0 is fixed to the measurement), the speed
  /// limit's as it is now.
  Box<kStateSize> stateBounds() const;
  /// The speed limit the vx bound follows, or null (settings.bounds.vx_max alone).
  const SpeedLimit* speedLimit() const { return speed_limit_; }
  /// Bounds on every interval's input.
  const Box<kInputSize>& inputBounds() const { return input_bounds_; }
  /// Bounds on e_y + eta at arc length s: the track less the half width and the margin.
  std::pair<double, double> trackBounds(double s) const;

  /// The shooting map of interval j for a horizon starting at s0 with `data`'s steps and
  /// models, with sensitivities if `a`, `b` are non-null.
  StateVector shoot(const OcpData& data, double s0, int j, const StateVector& x,
                    const InputVector& u, StateJacobian* a = nullptr,
                    InputJacobian* b = nullptr) const;

  /// The model's prediction of the state `t` seconds after x0 at s0 under the plan's inputs:
  /// the shooting intervals integrated one RK4 step at a time from x0 (not from the plan's
  /// nodes), the step that passes t shortened to end on it. The last state if the horizon
  /// ends sooner. The one-step-ahead prediction of the paper's RMSE_simulation (docs/method.md).
  StateVector predict(const OcpData& data, double s0, const StateVector& x0,
                      const OcpTrajectory& plan, double t) const;

  /// The states the time of an interval depends on, in the order of timeCurvature()'s rows.
  static constexpr int kTimeStates[4] = {kVx, kVy, kEpsi, kEy};
  /// The Hessian over (vx, vy, e_psi, e_y) of the time interval j takes at the rate of its
  /// start, h_j (1 - kappa e_y) / (vx cos e_psi - vy sin e_psi) [s per unit^2], for a horizon
  /// from s0. Gauss-Newton keeps this curvature, times the time row's multiplier: it is
  /// what makes speed cost something, convex in vx.
  Eigen::Matrix4d timeCurvature(double s0, int j, const StateVector& x) const;

  /// The cost's terms, in the order they are summed.
  const std::vector<std::shared_ptr<const CostTerm>>& costTerms() const { return cost_terms_; }
  /// The first cost term of type Term, or null.
  template <class Term>
  const Term* costTerm() const;
  /// Whether cost term `term` is evaluated at node j.
  bool costTermAt(const CostTerm& term, int j) const;
  /// The sum of the constant diagonal curvatures of the terms at node j (0..N).
  const DiagonalCurvature& diagonalCurvature(int j) const;

  /// The cost of a trajectory whose horizon starts at s0.
  double cost(const OcpData& data, double s0, const OcpTrajectory& trajectory) const;
  /// The cost's gradient at a trajectory whose horizon starts at s0, node by node: d/dx_j
  /// into state[j] (j = 0..N), d/du_j into input[j]. Both must already have the
  /// trajectory's sizes (nothing is allocated).
  void costGradient(const OcpData& data, double s0, const OcpTrajectory& trajectory,
                    std::vector<StateVector>& state, std::vector<InputVector>& input) const;
  /// Every cost term at node j, in order: their values summed; their gradients added and the
  /// Gauss-Newton curvature of those without a constant diagonal added where `out` asks.
  /// `u` is null at the terminal node.
  double addNodeCost(const OcpData& data, double s0, int j, const StateVector& x,
                     const InputVector* u, const NodeDerivatives& out) const;
  /// The terminal references (e_psi_ref, e_y_ref) at the end of a horizon from s0.
  std::pair<double, double> terminalReference(double s0) const;

  /// A trajectory for a cold start: the state held along the horizon (time at the state's
  /// speed), no input.
  OcpTrajectory coldStart(const StateVector& x0) const;
  /// The previous trajectory moved on by `distance` [m]: every node interpolated (linearly
  /// in s) at its new place, held past the old horizon's end, the time re-based to 0.
  OcpTrajectory shifted(const OcpTrajectory& previous, double distance) const;
  /// The same into `out` (not `previous`), which allocates nothing once it has the sizes.
  void shift(const OcpTrajectory& previous, double distance, OcpTrajectory& out) const;
  /// A per-node vector (e.g. duals) shifted the same way; `values` has one entry per node.
  template <class T>
  std::vector<T> shiftedPerNode(const std::vector<T>& values, double distance) const;
  /// The same into `out` (not `values`).
  template <class T>
  void shiftPerNode(const std::vector<T>& values, double distance, std::vector<T>& out) const;

  /// The state of a trajectory at time t [s] along it (linear between nodes, the last node
  /// past the end).
  StateVector stateAtTime(const OcpTrajectory& trajectory, double t) const;
  /// The arc length along the horizon [m] a trajectory reaches at time t [s] (linear
  /// between nodes, the horizon's length past the end).
  double distanceAtTime(const OcpTrajectory& trajectory, double t) const;

 private:
  /// The dynamics interval j is shot with in `data`: its own model, or dynamics().model().
  SpatialDynamics intervalDynamics(const OcpData& data, int j) const;

  OcpSettings settings_;
  const SpatialDynamics& dynamics_;
  const ReferenceLine& reference_;
  const IntervalModels* interval_models_;
  const SpeedLimit* speed_limit_;
  std::vector<std::shared_ptr<const CostTerm>> cost_terms_;
  DiagonalCurvature first_diagonal_, inner_diagonal_, terminal_diagonal_;  ///< node 0, 1..N-1, N
  double half_width_m_;
  std::vector<double> offsets_;
  std::vector<double> lengths_;
  std::vector<int> base_steps_;  ///< the steps of unprepared data
  Box<kStateSize> state_bounds_;
  Box<kInputSize> input_bounds_;
};

template <class Term>
const Term* Ocp::costTerm() const {
  for (const std::shared_ptr<const CostTerm>& term : cost_terms_) {
    if (const auto* found = dynamic_cast<const Term*>(term.get())) return found;
  }
  return nullptr;
}

template <class T>
std::vector<T> Ocp::shiftedPerNode(const std::vector<T>& values, double distance) const {
  std::vector<T> out;
  shiftPerNode(values, distance, out);
  return out;
}

template <class T>
void Ocp::shiftPerNode(const std::vector<T>& values, double distance, std::vector<T>& out) const {
  out.resize(values.size());
  const int last = static_cast<int>(values.size()) - 1;
  int k = 0;
  for (int j = 0; j <= last; ++j) {
    const double target = offsets_[std::min(j, intervals())] + distance;
    while (k < last && offsets_[k + 1] <= target) ++k;
    if (k >= last) {
      out[j] = values[last];
      continue;
    }
    const double w = std::clamp((target - offsets_[k]) / (offsets_[k + 1] - offsets_[k]), 0.0, 1.0);
    out[j] = (1.0 - w) * values[k] + w * values[k + 1];
  }
}

}  // namespace kart
