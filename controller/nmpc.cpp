#include "controller/nmpc.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "common/config.h"
#include "common/input_error.h"

namespace kart {

void validateNmpcSettings(const NmpcSettings& s, const std::string& source) {
  checkRanges(s, source);
}

std::string_view toString(CommandSource source) {
  switch (source) {
    case CommandSource::kSolver:
      return "solver";
    case CommandSource::kLaunch:
      return "launch";
    case CommandSource::kBackup:
      return "backup";
    case CommandSource::kFallback:
      return "fallback";
    case CommandSource::kSafeStop:
      return "safe_stop";
  }
  return "unknown";
}

NmpcController::NmpcController(const NmpcSettings& settings, const Ocp& ocp, OcpSolver& solver,
                               const KartParams& params)
    : settings_(settings),
      ocp_(ocp),
      data_(ocp.createData()),
      solver_(solver),
      limits_(commandLimitsOf(params)),
      wheelbase_(params.wheelbase()),
      map_linear_(params.steering.map_linear) {
  validateNmpcSettings(settings_, "NMPC settings");
}

Command NmpcController::launchCommand(const FrenetPose& frenet) const {
  // Steer back to the centre line, with the kinematic feed-forward delta = L kappa.
  const double feed_forward = ocp_.track().curvature(frenet.s) * wheelbase_ / map_linear_;
  const double steer = feed_forward - settings_.launch_offset_gain * frenet.e_y -
                       settings_.launch_heading_gain * frenet.e_psi;
  return {settings_.launch_acceleration_mps2, steer, 0.0};
}

Command NmpcController::safeStopCommand() const {
  return {-settings_.safe_stop_deceleration_mps2, last_command_.steer, 0.0};
}

Command NmpcController::planCommand(const OcpTrajectory& plan, double t) const {
  const StateVector x = ocp_.stateAtTime(plan, t);
  return {x(kAcc), x(kSteer), x(kTv)};
}

NmpcStep NmpcController::step(const Observation& observation) {
  const auto step_begin = std::chrono::steady_clock::now();
  const Command in_force = last_command_;
  NmpcStep out;
  const Track& track = ocp_.track();
  const bool finite = isFinite(observation);
  if (finite) {
    const Pose2 pose{observation.x, observation.y, observation.yaw};
    out.frenet =
        last_s_ ? track.toFrenet(pose, track.centreLine().wrap(*last_s_)) : track.toFrenet(pose);
  }
  // Progress unwrapped over laps, so that warm starts shift by the true distance.
  double s = out.frenet.s;
  if (finite && last_s_) {
    s = *last_s_ + track.centreLine().arcDistance(track.centreLine().wrap(*last_s_), out.frenet.s);
  }

  auto finish = [&](Command command, CommandSource source) {
    out.command = safeCommand(command, last_command_, limits_);
    out.source = source;
    last_command_ = out.command;
    if (finite) last_s_ = s;
    if (learner_ != nullptr && finite) {  // after the command: the next solve plans with it
      if (two_phase_) {
        pending_sample_ = {observation, in_force};  // prepare() learns it
      } else {
        out.learn_seconds = learner_->step(observation, in_force, step_begin);
        out.solve_seconds += out.learn_seconds;
      }
    }
    return out;
  };
  auto fail = [&]() {
    ++failures_;
    ++consecutive_failures_;
    if (consecutive_failures_ > settings_.max_consecutive_failures) safe_stop_ = true;
    if (!safe_stop_ && last_good_) {
      const double age = observation.time - last_good_time_;
      const OcpTrajectory& plan = last_good_->primal;
      if (std::isfinite(age) && age + settings_.control_period_s <= plan.x.back()(kTime)) {
        out.plan = &last_good_->primal;
        return finish(planCommand(plan, age + settings_.control_period_s),
                      CommandSource::kFallback);
      }
    }
    return finish(safeStopCommand(), CommandSource::kSafeStop);
  };

  if (safe_stop_) return finish(safeStopCommand(), CommandSource::kSafeStop);
  if (!finite) return fail();
  const bool launching = !last_good_ && observation.vx < settings_.launch_speed_m_per_s;
  if (launching && !settings_.launch_warm_up) {
    return finish(launchCommand(out.frenet), CommandSource::kLaunch);
  }

  StateVector x0;
  x0 << std::max(observation.vx, ocp_.settings().bounds.vx_min), observation.vy,
      observation.yaw_rate, out.frenet.e_psi, out.frenet.e_y, last_command_.acc,
      last_command_.steer, last_command_.tv, 0.0;
  // The prepared solve if the kart is where it was prepared for: the horizon then starts
  // at the prepared arc length (within the tolerance of the measured one).
  const bool use_prepared =
      have_prepared_ && std::abs(s - prepared_s_) <= settings_.prepared_distance_tolerance_m;
  const double solve_s = use_prepared ? prepared_s_ : s;
  const double solve_s0 = use_prepared ? track.centreLine().wrap(prepared_s_) : out.frenet.s;
  // The warm start: prepare()'s (the solver's preparation holds its address), else the last
  // plan moved on, else none.
  const OcpSolution* warm = nullptr;
  if (use_prepared) {
    ++prepared_steps_;
    warm = &prepared_;
  } else if (previous_) {
    shiftSolution(ocp_, *previous_, s - *previous_solve_s_, shifted_);
    warm = &shifted_;
  } else if (launching) {
    // The warm-up's first solve iterates from the cold start as every step does from its
    // warm start: no tick pays for a converged cold solve.
    shifted_.primal = ocp_.coldStart(x0);
    shifted_.has_duals = false;
    warm = &shifted_;
  }
  // Prepares `ocp` around the warm start (or a cold one) and solves it, adding the time and
  // iterations to the step's. The result is the solver's own (a prepared solve's, valid
  // until the solver's next call) or `storage`.
  auto solve = [&](const Ocp& ocp, OcpData& data, OcpSolver& solver,
                   SolveResult& storage) -> const SolveResult& {
    const auto begin = std::chrono::steady_clock::now();
    const bool prepared = use_prepared && &ocp == &ocp_;  // prepare() did the OCP's part
    if (!prepared) ocp.prepare(data, warm ? warm->primal : ocp.coldStart(x0));
    const double prepare_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    const SolveResult* result = &storage;
    if (prepared && prepared_by_solver_) {
      result = &solver.solvePrepared(ocp, data, solve_s0, x0, *warm);
    } else {
      storage = solver.solve(ocp, data, solve_s0, x0, warm);
    }
    out.iterations += result->iterations;
    out.solve_seconds += prepare_seconds + result->solve_seconds;
    out.feedback_seconds += result->feedback_seconds;
    out.rescued = out.rescued || result->rescued;
    return *result;
  };
  const auto usable = [&](const Ocp& ocp, const SolveResult& result) {
    const bool converged_enough =
        result.status == SolveStatus::kSolved ||
        (result.status == SolveStatus::kIterationLimit &&
         result.constraint_violation <= settings_.unconverged_violation_max);
    const OcpTrajectory& plan = result.solution.primal;
    return converged_enough && static_cast<int>(plan.x.size()) == ocp.intervals() + 1 &&
           static_cast<int>(plan.u.size()) == ocp.intervals();
  };
  const SolveResult* result = &solve(ocp_, data_, solver_, primary_result_);
  out.solve_status = result->status;  // the primary's, also when the backup plans
  // Its further iterations, if the solver left them for after the command (refinePrepared).
  refine_s0_ = solve_s0;
  refine_pending_ = use_prepared && prepared_by_solver_ && usable(ocp_, *result);
  if (launching) {  // the warm-up: the next solve starts from this plan, the launch rule drives
    if (usable(ocp_, *result)) {
      previous_ = result->solution;
      previous_solve_s_ = solve_s;
    } else {
      previous_.reset();  // start again from the cold start
    }
    return finish(launchCommand(out.frenet), CommandSource::kLaunch);
  }
  const Ocp* planner = &ocp_;
  CommandSource source = CommandSource::kSolver;
  const auto largest_slack = [](const SolveResult& r) {
    double largest = 0.0;
    for (const InputVector& u : r.solution.primal.u) {
      largest = std::max(largest, std::abs(u(kSlack)));
    }
    return largest;
  };
  if (!usable(ocp_, *result)) {
    if (backup_ocp_ == nullptr) return fail();
    result = &solve(*backup_ocp_, *backup_data_, *backup_solver_, backup_result_);
    if (!usable(*backup_ocp_, *result)) return fail();
    ++failures_;  // the primary's
    ++backups_;
    planner = backup_ocp_;
    source = CommandSource::kBackup;
    refine_pending_ = false;
  } else if (backup_ocp_ != nullptr &&
             largest_slack(*result) > ocp_.settings().bounds.track_margin_m) {
    // The plan leaves the track (its slack takes the kart past the edge): if the backup's
    // model finds one that leaves it less, that one is driven.
    const SolveResult& backup = solve(*backup_ocp_, *backup_data_, *backup_solver_, backup_result_);
    if (usable(*backup_ocp_, backup) && largest_slack(backup) < largest_slack(*result)) {
      result = &backup;
      refine_pending_ = false;
      ++backups_;
      planner = backup_ocp_;
      source = CommandSource::kBackup;
    }
  }
  const OcpTrajectory& plan = result->solution.primal;
  consecutive_failures_ = 0;
  last_good_ = result->solution;
  last_good_time_ = observation.time;
  previous_ = result->solution;
  previous_solve_s_ = solve_s;
  for (const InputVector& u : last_good_->primal.u) {
    out.max_slack = std::max(out.max_slack, std::abs(u(kSlack)));
  }
  out.plan = &last_good_->primal;
  const OcpData& planner_data = planner == &ocp_ ? data_ : *backup_data_;
  const StateVector predicted =
      planner->predict(planner_data, solve_s0, x0, plan, settings_.control_period_s);
  out.predicted_velocity = Eigen::Vector3d(predicted(kVx), predicted(kVy), predicted(kYawRate));
  return finish(planCommand(last_good_->primal, settings_.control_period_s), source);
}

NmpcPreparation NmpcController::prepare() {
  two_phase_ = true;
  NmpcPreparation out;
  const auto begin = std::chrono::steady_clock::now();
  const auto since_begin = [&begin]() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  };
  // The last solve's further iterations, for a better warm start than its first QP's plan.
  if (refine_pending_ && previous_) {
    out.iterations = solver_.refinePrepared(ocp_, data_, refine_s0_, *previous_);
  }
  refine_pending_ = false;
  if (pending_sample_ && learner_ != nullptr) {
    out.learn_seconds =
        learner_->step(pending_sample_->observation, pending_sample_->in_force, begin);
  }
  pending_sample_.reset();
  have_prepared_ = false;
  prepared_by_solver_ = false;
  if (safe_stop_ || !previous_ || !previous_solve_s_ || !last_s_) {
    out.seconds = since_begin();
    return out;
  }
  // Where the kart will be at the next tick: from where the last measurement put it, as far
  // along as the plan goes in a control period.
  const double ahead = *last_s_ - *previous_solve_s_ +
                       ocp_.distanceAtTime(previous_->primal, settings_.control_period_s);
  prepared_s_ = *previous_solve_s_ + ahead;
  shiftSolution(ocp_, *previous_, ahead, prepared_);
  have_prepared_ = true;
  ocp_.prepare(data_, prepared_.primal);
  prepared_by_solver_ =
      solver_.prepareSolve(ocp_, data_, ocp_.track().centreLine().wrap(prepared_s_), prepared_);
  out.prepared = true;
  out.seconds = since_begin();
  return out;
}

}  // namespace kart
