#include "controller/ocp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "common/config.h"
#include "common/gravity.h"
#include "common/input_error.h"
#include "controller/rk4.h"
#include "models/rear_grip_estimate.h"

namespace kart {

void validateOcpSettings(const OcpSettings& s, const std::string& source) {
  checkRanges(s, source);
  if (s.uniform_intervals == 0) {
    if (s.grid.empty()) throw InputError(source, 0, "grid", "needs at least one node");
    if (s.grid.size() > static_cast<std::size_t>(kMaxOcpIntervals)) {
      throw InputError(source, 0, "grid",
                       "has more than " + std::to_string(kMaxOcpIntervals) + " nodes");
    }
    double previous = 0.0;
    for (const double g : s.grid) {
      if (g != std::round(g) || !(g > previous)) {
        throw InputError(source, 0, "grid", "must be increasing whole base-step indices > 0");
      }
      previous = g;
    }
  }
  if (!(s.bounds.vx_max > s.bounds.vx_min)) {
    throw InputError(source, 0, "bounds.vx_max", "must be above vx_min");
  }
  if (!(s.bounds.acc_min < 0.0 && s.bounds.acc_max > 0.0)) {
    throw InputError(source, 0, "bounds.acc_min", "need acc_min < 0 < acc_max");
  }
}

namespace {
constexpr double kGripSmoothing2 = 1e-2;  // eps^2 of RearGrip [m^2/s^4]
}  // namespace

RearGrip::RearGrip(const KartParams& params, double use)
    : brake_share_((1.0 - params.drive.brake_front_share) * params.wheelbase() /
                   params.chassis.cog_to_front_m),
      drive_share_(params.wheelbase() / params.chassis.cog_to_front_m),
      available_(use * params.tyre_rear.d),
      transfer_(params.chassis.cog_height_m / (kGravity * params.chassis.cog_to_front_m)) {
  if (!(use > 0.0)) throw std::invalid_argument("rear grip: the use must be > 0");
}

double RearGrip::excess(const StateVector& x, double share, StateVector* gradient) const {
  const double acc = x(kAcc);
  const double axle_share = acc < 0.0 ? brake_share_ : drive_share_;
  const double ax = axle_share * acc;
  const double available = share * available_;
  const double ay = x(kVx) * x(kYawRate);
  const double demand = std::sqrt(ax * ax + ay * ay + kGripSmoothing2);
  if (gradient != nullptr) {
    gradient->setZero();
    (*gradient)(kVx) = ay * x(kYawRate) / demand;
    (*gradient)(kYawRate) = ay * x(kVx) / demand;
    (*gradient)(kAcc) = ax * axle_share / demand - available * transfer_;
  }
  return demand - available * (1.0 + transfer_ * acc);
}

Ocp::Ocp(const OcpSettings& settings, const SpatialDynamics& dynamics,
         const ReferenceLine& reference, const KartParams& params,
         const IntervalModels* interval_models, const UncertaintyPenalty& penalty,
         const SpeedLimit* speed_limit, const RearGripEstimate* rear_grip)
    : settings_(settings),
      dynamics_(dynamics),
      reference_(reference),
      interval_models_(interval_models),
      penalty_(penalty),
      speed_limit_(speed_limit),
      rear_grip_(params, settings.bounds.rear_grip_use),
      rear_grip_estimate_(rear_grip),
      half_width_m_(params.chassis.half_width_m) {
  validateOcpSettings(settings_, "OCP settings");
  if (!(penalty_.weight >= 0.0) || !(penalty_.scale.array() > 0.0).all() ||
      !penalty_.limit.allFinite()) {
    throw std::invalid_argument("OCP: the uncertainty penalty needs weight >= 0 and scales > 0");
  }
  offsets_.push_back(0.0);
  if (settings_.uniform_intervals > 0) {
    const double length = settings_.horizon_base_steps * settings_.base_step_m;
    for (int j = 1; j <= settings_.uniform_intervals; ++j) {
      offsets_.push_back(length * j / settings_.uniform_intervals);
    }
  } else {
    for (const double g : settings_.grid) offsets_.push_back(g * settings_.base_step_m);
  }
  for (std::size_t j = 0; j + 1 < offsets_.size(); ++j) {
    lengths_.push_back(offsets_[j + 1] - offsets_[j]);
    base_steps_.push_back(
        settings_.rk4_steps_per_interval > 0
            ? settings_.rk4_steps_per_interval
            : static_cast<int>(std::ceil(lengths_.back() / settings_.rk4_step_m - 1e-9)));
  }
  const OcpBounds& b = settings_.bounds;
  constexpr double kFree = 1e20;  // Ipopt reads >= 1e19 as no bound
  state_bounds_.lower << b.vx_min, -b.vy_max, -kFree, -b.heading_max, -kFree, b.acc_min,
      -b.steer_max, -b.tv_max, -kFree;
  state_bounds_.upper << b.vx_max, b.vy_max, kFree, b.heading_max, kFree, b.acc_max, b.steer_max,
      b.tv_max, kFree;
  input_bounds_.lower << -b.d_acc_max, -b.d_steer_max, -b.d_tv_max, -b.slack_max;
  input_bounds_.upper << b.d_acc_max, b.d_steer_max, b.d_tv_max, b.slack_max;
}

Box<kStateSize> Ocp::stateBounds() const {
  Box<kStateSize> bounds = state_bounds_;
  if (speed_limit_ != nullptr) {
    const double floor = 2.0 * settings_.bounds.vx_min;
    bounds.upper(kVx) = std::min(bounds.upper(kVx), std::max(speed_limit_->vxMax(), floor));
  }
  return bounds;
}

OcpData Ocp::createData() const {
  OcpData data;
  data.owner_ = this;
  data.steps_ = base_steps_;
  if (interval_models_ != nullptr) data.intervals_ = interval_models_->createData(intervals());
  return data;
}

void Ocp::prepare(OcpData& data, const OcpTrajectory& guess) const {
  if (data.owner_ != this) throw std::invalid_argument("OCP: prepare() with another OCP's data");
  if (settings_.rk4_steps_per_interval == 0 && settings_.rk4_step_per_speed_squared > 0.0 &&
      static_cast<int>(guess.x.size()) == intervals() + 1) {
    for (int j = 0; j < intervals(); ++j) {
      const double speed =
          std::max(settings_.bounds.vx_min, std::min(guess.x[j](kVx), guess.x[j + 1](kVx)));
      const double step =
          std::max(settings_.rk4_step_m, settings_.rk4_step_per_speed_squared * speed * speed);
      data.steps_[j] = static_cast<int>(std::ceil(lengths_[j] / step - 1e-9));
    }
  }
  if (interval_models_ != nullptr) interval_models_->prepare(guess, *data.intervals_);
}

std::pair<double, double> Ocp::trackBounds(double s) const {
  const double shrink = half_width_m_ + settings_.bounds.track_margin_m;
  double lower = -(track().widthRight(s) - shrink);
  double upper = track().widthLeft(s) - shrink;
  if (lower > upper) lower = upper = 0.5 * (lower + upper);  // narrower than the kart
  return {lower, upper};
}

SpatialDynamics Ocp::intervalDynamics(const OcpData& data, int j) const {
  return {intervalModel(data, j), track()};
}

StateVector Ocp::shoot(const OcpData& data, double s0, int j, const StateVector& x,
                       const InputVector& u, StateJacobian* a, InputJacobian* b) const {
  return integrateRk4(intervalDynamics(data, j), s0 + offsets_[j], lengths_[j],
                      data.integrationSteps(j), x, u, a, b);
}

StateVector Ocp::predict(const OcpData& data, double s0, const StateVector& x0,
                         const OcpTrajectory& plan, double t) const {
  const double until = x0(kTime) + t;
  StateVector x = x0;
  for (int j = 0; j < intervals() && j < static_cast<int>(plan.u.size()); ++j) {
    const SpatialDynamics interval = intervalDynamics(data, j);
    const int steps = data.integrationSteps(j);
    const double h = lengths_[j] / steps;
    for (int i = 0; i < steps; ++i) {
      const double s = s0 + offsets_[j] + i * h;
      const StateVector next = integrateRk4(interval, s, h, 1, x, plan.u[j]);
      if (next(kTime) >= until) {
        const double span = next(kTime) - x(kTime);
        const double fraction = span > 0.0 ? std::clamp((until - x(kTime)) / span, 0.0, 1.0) : 1.0;
        return integrateRk4(interval, s, fraction * h, 1, x, plan.u[j]);
      }
      x = next;
    }
  }
  return x;
}

Eigen::Matrix4d Ocp::timeCurvature(double s0, int j, const StateVector& x) const {
  // T = h n / d with n = 1 - kappa e_y and d = vx cos e_psi - vy sin e_psi; n is linear, so
  // T_ab = h (-(n_a d_b + n_b d_a) / d^2 - n d_ab / d^2 + 2 n d_a d_b / d^3).
  const double kappa = track().curvature(s0 + offsets_[j]);
  const double h = lengths_[j];
  const double c = std::cos(x(kEpsi)), s = std::sin(x(kEpsi));
  const double d = x(kVx) * c - x(kVy) * s;
  const double n = 1.0 - kappa * x(kEy);
  const Eigen::Vector4d d_a(c, -s, -x(kVx) * s - x(kVy) * c, 0.0);
  const Eigen::Vector4d n_a(0.0, 0.0, 0.0, -kappa);
  Eigen::Matrix4d d_ab = Eigen::Matrix4d::Zero();
  d_ab(0, 2) = d_ab(2, 0) = -s;
  d_ab(1, 2) = d_ab(2, 1) = -c;
  d_ab(2, 2) = -d;
  const Eigen::Matrix4d cross = n_a * d_a.transpose();
  return h * (-(cross + cross.transpose()) / (d * d) - n * d_ab / (d * d) +
              2.0 * n * d_a * d_a.transpose() / (d * d * d));
}

const AccelerationModel& Ocp::intervalModel(const OcpData& data, int j) const {
  return interval_models_ != nullptr
             ? interval_models_->intervalModel(*data.intervalModelsData(), j)
             : dynamics_.model();
}

bool Ocp::penalisesUncertainty() const {
  return penalty_.weight > 0.0 &&
         (interval_models_ != nullptr ? interval_models_->hasUncertainty()
                                      : dynamics_.model().hasUncertainty());
}

Eigen::Vector2d Ocp::uncertaintyResidual(const OcpData& data, int j, const StateVector& x,
                                         UncertaintyJacobian* jacobian) const {
  if (jacobian != nullptr) jacobian->setZero();
  if (j < 1 || j >= intervals() || !penalisesUncertainty()) return Eigen::Vector2d::Zero();
  const AccelerationModel& model = intervalModel(data, j);
  const AccelerationInput input = accelerationInputOf(x);
  // Within its bound a node costs nothing: the stds (and gradients) only above it.
  AccelerationJacobian d_std;
  const AccelerationOutput std =
      model.standardDeviationAbove(input, penalty_.limit, jacobian != nullptr ? &d_std : nullptr);
  const double root = std::sqrt(penalty_.weight * lengths_[j]);
  Eigen::Vector2d residual;
  for (int i = 0; i < 2; ++i) {
    const double excess = std(i) - penalty_.limit(i);
    residual(i) = excess > 0.0 ? root * excess / penalty_.scale(i) : 0.0;
    if (jacobian == nullptr || excess <= 0.0) continue;
    // The model input is the state's [vx, vy, yaw_rate, acc_cmd, steer, tv].
    for (int k = 0; k < 6; ++k) {
      (*jacobian)(i, kAccelerationInputStates[k]) = root * d_std(i, k) / penalty_.scale(i);
    }
  }
  return residual;
}

void Ocp::addUncertaintyCurvature(const OcpData& data, int j, const StateVector& x,
                                  Eigen::Matrix<double, kStateSize, kStateSize>& hessian) const {
  if (j < 1 || j >= intervals() || !penalisesUncertainty()) return;
  UncertaintyJacobian jacobian;
  uncertaintyResidual(data, j, x, &jacobian);
  hessian.noalias() += jacobian.transpose() * jacobian;
}

double Ocp::rearGripShare() const {
  return rear_grip_estimate_ != nullptr ? rear_grip_estimate_->share() : 1.0;
}

double Ocp::rearGripResidual(int j, const StateVector& x, StateVector* jacobian) const {
  if (jacobian != nullptr) jacobian->setZero();
  if (j < 1 || j >= intervals() || !penalisesRearGrip()) return 0.0;
  StateVector gradient;
  const double excess =
      rear_grip_.excess(x, rearGripShare(), jacobian != nullptr ? &gradient : nullptr);
  if (excess <= 0.0) return 0.0;
  const double root = std::sqrt(settings_.weights.rear_grip * lengths_[j]);
  if (jacobian != nullptr) *jacobian = root * gradient;
  return root * excess;
}

void Ocp::addRearGripCurvature(int j, const StateVector& x,
                               Eigen::Matrix<double, kStateSize, kStateSize>& hessian) const {
  StateVector jacobian;
  if (rearGripResidual(j, x, &jacobian) > 0.0) hessian.noalias() += jacobian * jacobian.transpose();
}

InputVector Ocp::inputWeights() const {
  const OcpWeights& w = settings_.weights;
  InputVector weights;
  weights << w.d_acc, w.d_steer, w.d_tv, w.slack;
  return weights;
}

StateVector Ocp::stateWeights() const {
  StateVector weights = StateVector::Zero();
  weights(kVy) = settings_.weights.lateral_velocity;
  weights(kTv) = settings_.weights.torque_vectoring;
  return weights;
}

std::pair<double, double> Ocp::terminalReference(double s0) const {
  const double s = track().centreLine().wrap(s0 + horizon());
  return {reference_.headingOffset(s), reference_.lateralOffset(s)};
}

double Ocp::cost(const OcpData& data, double s0, const OcpTrajectory& trajectory) const {
  const InputVector weights = inputWeights();
  const StateVector state_weights = stateWeights();
  double total = 0.0;
  for (const InputVector& u : trajectory.u) total += 0.5 * u.dot(weights.cwiseProduct(u));
  for (int j = 0; j < intervals(); ++j) {
    total += 0.5 * trajectory.x[j].dot(state_weights.cwiseProduct(trajectory.x[j]));
  }
  if (penalisesUncertainty()) {
    for (int j = 1; j < intervals(); ++j) {
      total += 0.5 * uncertaintyResidual(data, j, trajectory.x[j], nullptr).squaredNorm();
    }
  }
  if (penalisesRearGrip()) {
    for (int j = 1; j < intervals(); ++j) {
      total += 0.5 * std::pow(rearGripResidual(j, trajectory.x[j], nullptr), 2);
    }
  }
  const StateVector& x = trajectory.x.back();
  const auto [heading_ref, offset_ref] = terminalReference(s0);
  const OcpWeights& w = settings_.weights;
  total += 0.5 * (w.terminal_time * x(kTime) * x(kTime) +
                  w.terminal_heading * std::pow(x(kEpsi) - heading_ref, 2) +
                  w.terminal_offset * std::pow(x(kEy) - offset_ref, 2));
  return total;
}

void Ocp::costGradient(const OcpData& data, double s0, const OcpTrajectory& trajectory,
                       std::vector<StateVector>& state, std::vector<InputVector>& input,
                       std::vector<UncertaintyJacobian>* uncertainty_jacobians) const {
  const InputVector weights = inputWeights();
  const StateVector state_weights = stateWeights();
  for (int j = 0; j < intervals(); ++j) {
    input[j] = weights.cwiseProduct(trajectory.u[j]);
    state[j] = state_weights.cwiseProduct(trajectory.x[j]);
  }
  if (uncertainty_jacobians != nullptr) {
    for (UncertaintyJacobian& jacobian : *uncertainty_jacobians) jacobian.setZero();
  }
  if (penalisesUncertainty()) {
    UncertaintyJacobian local;
    for (int j = 1; j < intervals(); ++j) {
      UncertaintyJacobian& jacobian = uncertainty_jacobians ? (*uncertainty_jacobians)[j] : local;
      const Eigen::Vector2d residual = uncertaintyResidual(data, j, trajectory.x[j], &jacobian);
      state[j].noalias() += jacobian.transpose() * residual;
    }
  }
  if (penalisesRearGrip()) {
    StateVector jacobian;
    for (int j = 1; j < intervals(); ++j) {
      const double residual = rearGripResidual(j, trajectory.x[j], &jacobian);
      if (residual > 0.0) state[j] += residual * jacobian;
    }
  }
  const StateVector& x = trajectory.x.back();
  const auto [heading_ref, offset_ref] = terminalReference(s0);
  const OcpWeights& w = settings_.weights;
  StateVector& end = state[intervals()];
  end.setZero();
  end(kTime) = w.terminal_time * x(kTime);
  end(kEpsi) = w.terminal_heading * (x(kEpsi) - heading_ref);
  end(kEy) = w.terminal_offset * (x(kEy) - offset_ref);
}

OcpTrajectory Ocp::coldStart(const StateVector& x0) const {
  OcpTrajectory trajectory;
  const double speed = std::max(x0(kVx), settings_.bounds.vx_min);
  for (int j = 0; j <= intervals(); ++j) {
    StateVector x = x0;
    x(kTime) = x0(kTime) + offsets_[j] / speed;
    trajectory.x.push_back(x);
  }
  trajectory.u.assign(intervals(), InputVector::Zero());
  return trajectory;
}

OcpTrajectory Ocp::shifted(const OcpTrajectory& previous, double distance) const {
  OcpTrajectory out;
  shift(previous, distance, out);
  return out;
}

void Ocp::shift(const OcpTrajectory& previous, double distance, OcpTrajectory& out) const {
  shiftPerNode(previous.x, distance, out.x);
  shiftPerNode(previous.u, distance, out.u);
  // Past the old horizon the held state still travels: extend its time at its speed.
  const double end = horizon();
  for (int j = 0; j <= intervals(); ++j) {
    const double beyond = offsets_[j] + distance - end;
    if (beyond > 0.0) {
      out.x[j](kTime) += beyond / std::max(out.x[j](kVx), settings_.bounds.vx_min);
    }
  }
  const double t0 = out.x[0](kTime);
  for (StateVector& x : out.x) x(kTime) -= t0;
}

namespace {

/// Where time t falls along a trajectory: the node j before it and the weight w in [0, 1]
/// of node j + 1 (the last node, weight 0, past the end).
std::pair<int, double> nodeAtTime(const OcpTrajectory& trajectory, double t) {
  const std::vector<StateVector>& x = trajectory.x;
  for (std::size_t j = 0; j + 1 < x.size(); ++j) {
    if (t <= x[j + 1](kTime)) {
      const double span = x[j + 1](kTime) - x[j](kTime);
      return {static_cast<int>(j),
              span > 0.0 ? std::clamp((t - x[j](kTime)) / span, 0.0, 1.0) : 1.0};
    }
  }
  return {static_cast<int>(x.size()) - 1, 0.0};
}

}  // namespace

StateVector Ocp::stateAtTime(const OcpTrajectory& trajectory, double t) const {
  const auto [j, w] = nodeAtTime(trajectory, t);
  const auto node = static_cast<std::size_t>(j);
  if (w == 0.0) return trajectory.x[node];
  return (1.0 - w) * trajectory.x[node] + w * trajectory.x[node + 1];
}

double Ocp::distanceAtTime(const OcpTrajectory& trajectory, double t) const {
  const auto [j, w] = nodeAtTime(trajectory, t);
  if (w == 0.0) return nodeOffset(j);
  return (1.0 - w) * nodeOffset(j) + w * nodeOffset(j + 1);
}

}  // namespace kart
