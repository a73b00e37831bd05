#include "controller/ocp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "common/config.h"
#include "common/gravity.h"
#include "common/input_error.h"
#include "controller/costs/cost_terms.h"
#include "controller/rk4.h"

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

Ocp::Ocp(const OcpSettings& settings, const SpatialDynamics& dynamics,
         const ReferenceLine& reference, const KartParams& params, OcpOptions options)
    : settings_(settings),
      dynamics_(dynamics),
      reference_(reference),
      interval_models_(options.interval_models),
      speed_limit_(options.speed_limit),
      half_width_m_(params.chassis.half_width_m) {
  validateOcpSettings(settings_, "OCP settings");
  validateUncertaintyPenalty(options.penalty);
  const bool uncertain = interval_models_ != nullptr ? interval_models_->hasUncertainty()
                                                     : dynamics_.model().hasUncertainty();
  cost_terms_ = makeCostTerms({settings_, params, uncertain, options.penalty, options.rear_grip});
  for (std::shared_ptr<const CostTerm>& term : options.extra_cost_terms) {
    if (term == nullptr) throw std::invalid_argument("OCP: a null cost term");
    cost_terms_.push_back(std::move(term));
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
  for (const std::shared_ptr<const CostTerm>& term : cost_terms_) {
    const DiagonalCurvature* diagonal = term->diagonal();
    if (term->nodes() == CostNodes::kTerminal && diagonal == nullptr) {
      throw std::invalid_argument("OCP: a terminal cost term needs a constant diagonal");
    }
    if (diagonal == nullptr) continue;
    for (const int j : {0, 1, intervals()}) {
      if (!costTermAt(*term, j)) continue;
      DiagonalCurvature& sum =
          j == 0 ? first_diagonal_ : (j == intervals() ? terminal_diagonal_ : inner_diagonal_);
      sum.state += diagonal->state;
      sum.input += diagonal->input;
    }
  }
}

bool Ocp::costTermAt(const CostTerm& term, int j) const {
  switch (term.nodes()) {
    case CostNodes::kStages:
      return j >= 0 && j < intervals();
    case CostNodes::kInnerStages:
      return j >= 1 && j < intervals();
    case CostNodes::kTerminal:
      return j == intervals();
  }
  return false;
}

const DiagonalCurvature& Ocp::diagonalCurvature(int j) const {
  if (j == 0) return first_diagonal_;
  return j == intervals() ? terminal_diagonal_ : inner_diagonal_;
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

std::pair<double, double> Ocp::terminalReference(double s0) const {
  const double s = track().centreLine().wrap(s0 + horizon());
  return {reference_.headingOffset(s), reference_.lateralOffset(s)};
}

double Ocp::cost(const OcpData& data, double s0, const OcpTrajectory& trajectory) const {
  const CostContext context{*this, data, s0};
  double total = 0.0;
  for (const std::shared_ptr<const CostTerm>& term : cost_terms_) {
    for (int j = 0; j <= intervals(); ++j) {
      if (!costTermAt(*term, j)) continue;
      const InputVector* u = j < intervals() ? &trajectory.u[j] : nullptr;
      total += term->evaluate(context, j, trajectory.x[j], u, {});
    }
  }
  return total;
}

void Ocp::costGradient(const OcpData& data, double s0, const OcpTrajectory& trajectory,
                       std::vector<StateVector>& state, std::vector<InputVector>& input) const {
  const CostContext context{*this, data, s0};
  for (int j = 0; j <= intervals(); ++j) {
    state[j].setZero();
    if (j < intervals()) input[j].setZero();
  }
  for (const std::shared_ptr<const CostTerm>& term : cost_terms_) {
    for (int j = 0; j <= intervals(); ++j) {
      if (!costTermAt(*term, j)) continue;
      const bool stage = j < intervals();
      term->evaluate(context, j, trajectory.x[j], stage ? &trajectory.u[j] : nullptr,
                     {&state[j], stage ? &input[j] : nullptr, nullptr});
    }
  }
}

double Ocp::addNodeCost(const OcpData& data, double s0, int j, const StateVector& x,
                        const InputVector* u, const NodeDerivatives& out) const {
  const CostContext context{*this, data, s0};
  double total = 0.0;
  for (const std::shared_ptr<const CostTerm>& term : cost_terms_) {
    if (!costTermAt(*term, j)) continue;
    NodeDerivatives wanted = out;
    if (term->diagonal() != nullptr) wanted.curvature_xx = nullptr;  // the solver's diagonal
    total += term->evaluate(context, j, x, u, wanted);
  }
  return total;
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
