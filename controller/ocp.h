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

#include "common/range.h"
#include "models/kart_params.h"
#include "models/spatial_dynamics.h"
#include "tracks/reference_line.h"

namespace kart {

/// The paper's weights. Stage h_j = [d acc, d tv, d steer, eta], terminal
/// h_N = [t, e_psi - e_psi_ref, e_y - e_y_ref].
struct OcpWeights {
  double d_acc = 2e-3;
  double d_tv = 5e-2;
  double d_steer = 1e-2;
  double slack = 5e1;
  /// On vy^2 at every stage node: not in the paper (0 there). It keeps the plan out of the
  /// power slides the nominal model believes in and the plant does not survive
  /// (docs/controller.md).
  double lateral_velocity = 0.5;
  /// On tv^2 at every stage node: not in the paper (0 there). With only its rate penalised,
  /// torque vectoring is a direction the cost barely sees beside the steering
  /// (docs/controller.md).
  double torque_vectoring = 0.0;
  /// On the rear axle's grip excess (RearGrip) at every node j = 1..N-1, per metre of
  /// horizon: not in the paper. The soft form of a friction-ellipse constraint in which
  /// braking and cornering share the rear tyres (docs/controller.md). 0: off, the default.
  double rear_grip = 0.0;
  double terminal_time = 1e-1;
  double terminal_heading = 1e3;
  double terminal_offset = 1e2;

  template <class Visitor>
  void visit(Visitor& v) {
    v("d_acc", d_acc, "W on d acc_cmd / dt", Range{0, 1e8});
    v("d_tv", d_tv, "W on d tv / dt", Range{0, 1e8});
    v("d_steer", d_steer, "W on d steer / dt", Range{0, 1e8});
    v("slack", slack, "W on eta", Range{0, 1e8});
    v("lateral_velocity", lateral_velocity, "W on vy (ours; 0 is the paper's cost)", Range{0, 1e8});
    v("torque_vectoring", torque_vectoring, "W on tv (ours; 0 is the paper's cost)", Range{0, 1e8});
    v("rear_grip", rear_grip,
      "W on the rear axle's grip excess [1/(m (m/s^2)^2)] (ours; 0 is the paper's cost)",
      Range{0, 1e8});
    v("terminal_time", terminal_time, "W_N on t", Range{0, 1e8});
    v("terminal_heading", terminal_heading, "W_N on e_psi - e_psi_ref", Range{0, 1e8});
    v("terminal_offset", terminal_offset, "W_N on e_y - e_y_ref", Range{0, 1e8});
  }
};

/// The paper's bounds, with the kart's steering column where it is tighter (|beta| <= 0.5
/// rad is the column's range; the paper's +-pi/2 is a generic bound).
struct OcpBounds {
  double vx_min = 2.5, vx_max = 15.0;  ///< [m/s]; vx_min keeps s_dot away from 0
  /// |vy| [m/s]: not in the paper. Without it the OCP plans power slides through the
  /// hairpins (vy -5 m/s at 12 m/s) that the nominal model's rear tyre (C = 1.1, still
  /// rising at 60 deg of slip) believes in and the plant, whose inner rear wheel spins up,
  /// does not survive.
  double vy_max = 3.0;
  double heading_max = 1.5707963267948966;                    ///< |e_psi| [rad]
  double acc_min = -4.2, acc_max = 2.0;                       ///< [m/s^2]
  double steer_max = 0.5;                                     ///< |beta| [rad], the kart's column
  double tv_max = 1.7;                                        ///< |tv| [m/s^2]
  double d_acc_max = 1e3, d_tv_max = 1e2, d_steer_max = 1e1;  ///< rates [1/s]
  double slack_max = 5.0;                                     ///< |eta| [m]
  double track_margin_m = 0.5;  ///< the track bounds are shrunk by this beyond the half width
  /// The share of the rear axle's peak grip a plan may use free of cost (RearGrip::use).
  double rear_grip_use = 0.9;

  template <class Visitor>
  void visit(Visitor& v) {
    v("vx_min", vx_min, "[m/s]", Range::above(0, 50));
    v("vx_max", vx_max, "[m/s]", Range::above(0, 50));
    v("vy_max", vy_max, "|vy| [m/s] (ours: keeps plans out of slides the model cannot judge)",
      Range::above(0, 20));
    v("heading_max", heading_max, "|e_psi| [rad]", Range::above(0, 3.15));
    v("acc_min", acc_min, "[m/s^2]", Range{-50, 0});
    v("acc_max", acc_max, "[m/s^2]", Range{0, 50});
    v("steer_max", steer_max, "|beta| [rad]: the kart's column range (paper: pi/2)",
      Range::above(0, 1.6));
    v("tv_max", tv_max, "|tv| [m/s^2]", Range::above(0, 50));
    v("d_acc_max", d_acc_max, "|d acc_cmd / dt| [m/s^3]", Range::above(0, 1e4));
    v("d_tv_max", d_tv_max, "|d tv / dt| [m/s^3]", Range::above(0, 1e4));
    v("d_steer_max", d_steer_max, "|d steer / dt| [rad/s]", Range::above(0, 1e4));
    v("slack_max", slack_max, "|eta| [m]", Range{0, 100});
    v("track_margin_m", track_margin_m, "track bounds shrunk by this beyond the half width [m]",
      Range{0, 100});
    v("rear_grip_use", rear_grip_use, "share of the rear axle's peak grip a plan may use free",
      Range::above(0, 10));
  }
};

/// The most shooting intervals an OCP may have (a grid's nodes, uniform_intervals), which
/// bounds a solve's time and memory.
inline constexpr int kMaxOcpIntervals = 500;

/// The horizon, its grid, the integrator and the cost and bounds.
struct OcpSettings {
  double base_step_m = 0.3;  ///< length of one base step [m]
  /// Shooting nodes as base-step indices (the paper's G); node 0 is the start. Ignored when
  /// `uniform_intervals` > 0.
  std::vector<double> grid = {1,  2,  3,  4,  5,  6,  8,  10, 12, 14, 16, 18, 20, 23, 26, 29, 32,
                              35, 38, 41, 44, 47, 50, 53, 56, 59, 62, 65, 68, 71, 74, 77, 80};
  int uniform_intervals = 0;    ///< > 0: that many equal intervals over the same horizon
  int horizon_base_steps = 80;  ///< N: the horizon in base steps (for uniform grids)
  /// RK4 steps per shooting interval; 0: as many as make steps of at most rk4_step_m.
  int rk4_steps_per_interval = 0;
  /// The longest RK4 step [m] when rk4_steps_per_interval is 0. The nominal model's lateral
  /// modes are stiff in s at low speed (eigenvalue about -185 / vx^2 per metre): one step
  /// over a 0.9 m interval leaves RK4's stability region below ~8 m/s, 0.075 m keeps it
  /// above vx_min.
  double rk4_step_m = 0.075;
  /// > 0 (and rk4_steps_per_interval 0): before each solve (Ocp::prepare) every interval's
  /// step grows to this times the square of the initial guess's slowest speed on it [m per
  /// (m/s)^2], never below rk4_step_m. The stiff modes scale as 1 / vx^2, so 1/185 = 0.0054
  /// keeps h |lambda| <= 1, where RK4 damps them within 2 % of the exact decay (the laps
  /// raced with it: docs/controller.md). 0: rk4_step_m everywhere.
  double rk4_step_per_speed_squared = 1.0 / 185.0;
  OcpWeights weights;
  OcpBounds bounds;

  template <class Visitor>
  void visit(Visitor& v) {
    v("base_step_m", base_step_m, "one base step [m]", Range{0.01, 10});
    v("grid", grid, "shooting nodes as increasing base-step indices (the paper's G)",
      Range{1, 2000});
    v("uniform_intervals", uniform_intervals, "> 0: equal intervals instead of the grid",
      Range{0, kMaxOcpIntervals});
    v("horizon_base_steps", horizon_base_steps, "horizon in base steps for uniform grids",
      Range{1, 2000});
    v("rk4_steps_per_interval", rk4_steps_per_interval,
      "RK4 steps per shooting interval (the paper: 1); 0: steps of at most rk4_step_m",
      Range{0, 100});
    v("rk4_step_m", rk4_step_m, "longest RK4 step when rk4_steps_per_interval is 0 [m]",
      Range{0.01, 10});
    v("rk4_step_per_speed_squared", rk4_step_per_speed_squared,
      "> 0: steps grow with the guess's speed^2 times this before each solve [m s^2/m^2]",
      Range{0, 1});
    v("weights", weights, "");
    v("bounds", bounds, "");
  }
};

/// Throws InputError (naming `source` and the field) if the settings make no OCP.
void validateOcpSettings(const OcpSettings& settings, const std::string& source);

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

/// The cautious LbNMPC's penalty on the model's uncertainty along the plan: it keeps the
/// plan where the GP has data, as Hewing, Liniger and Zeilinger's cautious NMPC ("Cautious
/// NMPC with Gaussian process dynamics for autonomous miniature race cars", ECC 2018) keeps
/// it where the GP is certain. At every node j = 1..N-1, for each output i of interval j's
/// model, the cost adds
///   1/2 weight h_j (max(0, sigma_i(x_j) - limit_i) / scale_i)^2,
/// sigma_i the posterior standard deviation of the latent function at the node's model
/// input and h_j the interval's length [m]: a soft bound on the std, per metre of horizon.
/// Gauss-Newton keeps the square of the hinge's Jacobian as its curvature. A model without
/// uncertainty (the physics model) makes it zero.
struct UncertaintyPenalty {
  double weight = 0.0;  ///< [1/m]; 0: off (the paper's LbNMPC)
  /// The std each output may have free of cost, in the output's unit.
  AccelerationOutput limit = AccelerationOutput::Zero();
  /// The std's unit of cost per output (e.g. its GP's sigma_n), > 0.
  AccelerationOutput scale = AccelerationOutput::Ones();
};

/// The rear axle's grip a state asks for beyond what the axle has, from the kart's
/// parameters: braking and cornering share the rear tyres' friction ellipse (the plant's,
/// sim/tyre.h), which the prediction model (a GP above all) need not know. Per unit of the
/// mass the rear axle carries statically (m l_f / L), the axle transmits
///   a_x = share acc L / l_f   (share: the rear's part of the brakes when acc < 0, else 1:
///                              the motors drive the rear wheels),
///   a_y = vx r                (quasi-steady cornering: each axle carries its part of m a_y),
/// and its peak is D_r (1 + h acc / (g l_f)), D_r the rear Magic Formula's peak, with the
/// longitudinal load transfer. The excess is
///   sqrt(a_x^2 + a_y^2 + eps^2) - share use D_r (1 + h acc / (g l_f))   [m/s^2],
/// eps = 0.1 m/s^2 keeping it differentiable at rest, `share` the part of the kart's rear
/// grip the plant is believed to have (1, or an online estimate: RearGripEstimate). It
/// depends on vx, r and acc only.
class RearGrip {
 public:
  /// `use`: the share of the peak counted as available, > 0.
  RearGrip(const KartParams& params, double use);
  /// The excess at state x [m/s^2] (negative: grip to spare) on tyres with `share` (> 0) of
  /// the kart's rear grip, with d excess / dx into `gradient` if non-null.
  double excess(const StateVector& x, double share = 1.0, StateVector* gradient = nullptr) const;

 private:
  double brake_share_;  ///< share L / l_f when braking
  double drive_share_;  ///< L / l_f
  double available_;    ///< use D_r [m/s^2]
  double transfer_;     ///< h / (g l_f) [s^2/m]
};

/// Lower and upper bounds of one vector.
template <int Size>
struct Box {
  Eigen::Matrix<double, Size, 1> lower, upper;
};

/// The OCP of one track, one model and one set of settings: the problem (grid, cost, bounds,
/// dynamics, reference line, models). Immutable and cheap to query but for what its models
/// learn (their data and speed limit); what a solve adapts lives in its OcpData.
class Ocp {
 public:
  /// Holds references to `dynamics` and `reference` (which must outlive it). With
  /// `interval_models` (which must outlive it too) interval j is shot with
  /// interval_models->intervalModel(data, j) instead of dynamics.model(). `penalty`: the
  /// cost on the models' uncertainty (none by default). Throws std::invalid_argument for a
  /// penalty with a negative weight or a non-positive scale. With `speed_limit` (which must
  /// outlive it) the bound on vx is the lower of settings.bounds.vx_max and
  /// speed_limit->vxMax() at each stateBounds(), but not below 2 vx_min (a plan keeps room
  /// above its floor). With `rear_grip` (which must outlive it, and be on `params`) the
  /// rear-grip penalty counts its share() of the rear grip at each evaluation, else all of it.
  Ocp(const OcpSettings& settings, const SpatialDynamics& dynamics, const ReferenceLine& reference,
      const KartParams& params, const IntervalModels* interval_models = nullptr,
      const UncertaintyPenalty& penalty = {}, const SpeedLimit* speed_limit = nullptr,
      const RearGripEstimate* rear_grip = nullptr);

  const OcpSettings& settings() const { return settings_; }
  const SpatialDynamics& dynamics() const { return dynamics_; }
  const ReferenceLine& reference() const { return reference_; }
  const Track& track() const { return dynamics_.track(); }
  /// Whether the intervals have models of their own (else all use dynamics().model()).
  bool hasIntervalModels() const { return interval_models_ != nullptr; }
  /// The model interval j is shot with in `data`.
  const AccelerationModel& intervalModel(const OcpData& data, int j) const;
  const UncertaintyPenalty& uncertaintyPenalty() const { return penalty_; }
  /// Whether the cost has the uncertainty penalty: a weight, and models that have an
  /// uncertainty.
  bool penalisesUncertainty() const;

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

  /// The cost of a trajectory whose horizon starts at s0.
  double cost(const OcpData& data, double s0, const OcpTrajectory& trajectory) const;
  /// The uncertainty penalty's residual Jacobian at one node (zero at nodes without it).
  using UncertaintyJacobian = Eigen::Matrix<double, 2, kStateSize>;
  /// The cost's gradient at a trajectory whose horizon starts at s0, node by node: d/dx_j
  /// into state[j] (j = 0..N), d/du_j into input[j]. Both must already have the
  /// trajectory's sizes (nothing is allocated). With `uncertainty_jacobians` non-null (N
  /// entries) also the uncertainty penalty's residual Jacobian at every node, from the same
  /// evaluation, for its Gauss-Newton curvature J' J.
  void costGradient(const OcpData& data, double s0, const OcpTrajectory& trajectory,
                    std::vector<StateVector>& state, std::vector<InputVector>& input,
                    std::vector<UncertaintyJacobian>* uncertainty_jacobians = nullptr) const;
  /// The stage cost's diagonal Hessian (= its weights) on the input, in InputVector order.
  InputVector inputWeights() const;
  /// The stage cost's diagonal Hessian on the state (nodes 0..N-1), in StateVector order.
  /// (The uncertainty and rear-grip penalties' curvatures come on top:
  /// addUncertaintyCurvature, addRearGripCurvature.)
  StateVector stateWeights() const;
  /// The uncertainty penalty's residual at node j (1 <= j < N; zero otherwise and without
  /// the penalty), the cost being 1/2 |r|^2, with dr/dx_j into `jacobian` if non-null.
  Eigen::Vector2d uncertaintyResidual(const OcpData& data, int j, const StateVector& x,
                                      UncertaintyJacobian* jacobian) const;
  /// Adds the uncertainty penalty's Gauss-Newton curvature J' J at node j's state x to
  /// `hessian` (the node's state block).
  void addUncertaintyCurvature(const OcpData& data, int j, const StateVector& x,
                               Eigen::Matrix<double, kStateSize, kStateSize>& hessian) const;
  /// The rear axle's grip (from the settings' rear_grip_use).
  const RearGrip& rearGrip() const { return rear_grip_; }
  /// The share of it the penalty counts now: the estimate's, or 1.
  double rearGripShare() const;
  /// Whether the cost has the rear-grip penalty (a weight).
  bool penalisesRearGrip() const { return settings_.weights.rear_grip > 0.0; }
  /// The rear-grip penalty's residual at node j (1 <= j < N; zero otherwise and without the
  /// penalty), sqrt(W h_j) max(0, excess(x)), the cost being 1/2 r^2, with dr/dx into
  /// `jacobian` if non-null.
  double rearGripResidual(int j, const StateVector& x, StateVector* jacobian) const;
  /// Adds the rear-grip penalty's Gauss-Newton curvature J' J at node j's state x to
  /// `hessian` (the node's state block).
  void addRearGripCurvature(int j, const StateVector& x,
                            Eigen::Matrix<double, kStateSize, kStateSize>& hessian) const;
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
  UncertaintyPenalty penalty_;
  const SpeedLimit* speed_limit_;
  RearGrip rear_grip_;
  const RearGripEstimate* rear_grip_estimate_;
  double half_width_m_;
  std::vector<double> offsets_;
  std::vector<double> lengths_;
  std::vector<int> base_steps_;  ///< the steps of unprepared data
  Box<kStateSize> state_bounds_;
  Box<kInputSize> input_bounds_;
};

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
