#include "experiments/race.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/input_error.h"
#include "common/interrupt.h"
#include "controller/controller_stack.h"
#include "models/gp_model_file.h"
#include "models/nominal_model.h"
#include "models/prior_plus_gp.h"
#include "models/rear_grip_estimate.h"
#include "models/spatial_dynamics.h"
#include "sim/sim_vehicle.h"
#include "tracks/lap_counter.h"

namespace kart::experiments {
namespace {

/// The share of the rear grip the stack's plans count: its online estimate's, or 1.
double rearGripShareOf(const ControllerStack& stack) {
  return stack.rearGripEstimate() != nullptr ? stack.rearGripEstimate()->share() : 1.0;
}

/// Percentile p in [0, 1] of `values` (nearest rank); 0 for none.
double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

/// The plant time `settings` charge for `wall_seconds` of the controller's computing [s]:
/// the scaled wall time when measured, none otherwise.
double chargedCompute(const LatencySettings& settings, double wall_seconds) {
  return settings.mode == LatencyMode::kMeasured ? settings.cpu_scale * wall_seconds : 0.0;
}

/// The latency `settings` charge a step that took `wall_seconds` from read to send [s].
double chargedLatency(const LatencySettings& settings, double wall_seconds) {
  return settings.mode == LatencyMode::kFixed ? settings.seconds
                                              : chargedCompute(settings, wall_seconds);
}

/// The plant's own parameters now (its mismatch as the schedule has it).
KartParams plantNow(const KartParams& params, const sim::SimConfig& sim, double t) {
  return sim::plantParams(params, sim::mismatchAt(sim, t));
}

nlohmann::json lapsJson(const std::vector<LapFigures>& laps) {
  nlohmann::json out = nlohmann::json::array();
  for (const LapFigures& l : laps) {
    out.push_back({{"lap", l.lap},
                   {"time_s", l.time_s},
                   {"one_step_rmse",
                    {{"vy", l.one_step_rmse(0)},
                     {"yaw_rate", l.one_step_rmse(1)},
                     {"vy_truth", l.one_step_rmse_truth(0)},
                     {"yaw_rate_truth", l.one_step_rmse_truth(1)},
                     {"predictions", l.predictions}}},
                   {"max_violation_m", l.max_violation_m},
                   {"plant_phase", l.plant_phase},
                   {"rear_grip_share", l.rear_grip_share}});
  }
  return out;
}

nlohmann::json switchesJson(const std::vector<PlantSwitch>& switches) {
  nlohmann::json out = nlohmann::json::array();
  for (const PlantSwitch& w : switches) out.push_back({{"time_s", w.time_s}, {"phase", w.phase}});
  return out;
}

nlohmann::json summaryJson(const RaceOutcome& o, const Track& track, const RaceConfig& config) {
  const SolveTimeStatistics times = solveTimeStatistics(o.log, config.nmpc.control_period_s);
  const bool crashed = o.sim_status != "running" || o.safe_stop;
  return {{"track", track.name()},
          {"controller", enumName(config.controller)},
          {"gp_mode", config.controller == ControllerKind::kGp ? enumName(config.gp.mode) : ""},
          {"gp_prior", o.gp_prior},
          {"solver", enumName(config.solver)},
          {"laps_requested", o.laps_requested},
          {"laps_completed", o.lap_times_s.size()},
          {"lap_times_s", o.lap_times_s},
          {"crashed", crashed},
          {"sim_status", o.sim_status},
          {"safe_stop", o.safe_stop},
          {"max_track_violation_m", o.max_track_violation_m},
          {"solve_ms",
           {{"mean", times.mean},
            {"p50", times.p50},
            {"p99", times.p99},
            {"max", times.max},
            {"warm_max", times.warm_max}}},
          {"feedback_ms", {{"mean", times.feedback_mean}, {"max", times.feedback_max}}},
          {"latency", enumName(config.latency.mode)},
          {"latency_ms",
           {{"mean", times.latency_mean},
            {"p50", times.latency_p50},
            {"p99", times.latency_p99},
            {"max", times.latency_max}}},
          {"skipped_ticks", o.skipped_ticks},
          {"deadline_misses", times.deadline_misses},
          {"mean_iterations", times.mean_iterations},
          {"solver_failures", o.solver_failures},
          {"fallbacks", o.fallbacks},
          {"backups", o.backups},
          {"rescues", o.rescues},
          {"one_step_rmse",
           {{"vy", o.one_step_rmse(0)},
            {"yaw_rate", o.one_step_rmse(1)},
            {"vy_truth", o.one_step_rmse_truth(0)},
            {"yaw_rate_truth", o.one_step_rmse_truth(1)},
            {"predictions", o.one_step_predictions}}},
          {"coverage", {{"share", o.coverage}, {"nodes", o.coverage_nodes}}},
          {"laps", lapsJson(o.laps)},
          {"plant_switches", switchesJson(o.plant_switches)},
          {"online", o.online ? nlohmann::json{{"points_added", o.online->points_added},
                                               {"points_forgotten", o.online->points_forgotten},
                                               {"points_discounted", o.online->points_discounted},
                                               {"samples_offered", o.online->samples_offered},
                                               {"samples_dropped", o.online->samples_dropped},
                                               {"rear_grip_share", o.online->rear_grip_share}}
                              : nlohmann::json(nullptr)},
          {"online_points_added", o.online ? o.online->points_added : 0},
          {"sim_time_s", o.sim_time_s},
          {"wall_time_s", o.wall_time_s}};
}

void writeRaceLog(const std::string& path, const std::vector<RaceLogRow>& rows) {
  writeFileAtomically(path, [&rows](std::ostream& out) {
    out << "t,x,y,yaw,vx,vy,yaw_rate,ax,ay,s,e_y,e_psi,progress_m,acc_cmd,beta_cmd,tv_cmd,"
           "source,solve_status,iterations,solve_ms,max_slack_m,footprint_violation_m,"
           "one_step_error_vy,one_step_error_yaw_rate,feedback_ms,learn_ms,latency_ms,prepare_ms\n";
    out.precision(10);
    for (const RaceLogRow& r : rows) {
      const Observation& m = r.measured;
      out << r.time << ',' << m.x << ',' << m.y << ',' << m.yaw << ',' << m.vx << ',' << m.vy << ','
          << m.yaw_rate << ',' << m.ax << ',' << m.ay << ',' << r.frenet.s << ',' << r.frenet.e_y
          << ',' << r.frenet.e_psi << ',' << r.progress_m << ',' << r.command.acc << ','
          << r.command.steer << ',' << r.command.tv << ',' << toString(r.source) << ','
          << r.solve_status << ',' << r.iterations << ',' << r.solve_ms << ',' << r.max_slack_m
          << ',' << r.footprint_violation_m << ',';
      if (r.one_step_error) {
        out << (*r.one_step_error)(0) << ',' << (*r.one_step_error)(1);
      } else {
        out << ',';
      }
      out << ',' << r.feedback_ms << ',' << r.learn_ms << ',' << r.latency_ms << ',' << r.prepare_ms
          << '\n';
    }
  });
}

}  // namespace

SolveTimeStatistics solveTimeStatistics(const std::vector<RaceLogRow>& log,
                                        double control_period_s) {
  SolveTimeStatistics out;
  std::vector<double> ms, latency;
  double iterations = 0.0;
  for (const RaceLogRow& row : log) {
    latency.push_back(row.latency_ms);
    out.latency_mean += row.latency_ms / static_cast<double>(log.size());
    if (row.solve_status.empty()) continue;
    ms.push_back(row.solve_ms);
    iterations += row.iterations;
    out.feedback_mean += row.feedback_ms;
    out.feedback_max = std::max(out.feedback_max, row.feedback_ms);
    if (row.solve_ms > 1e3 * control_period_s) ++out.deadline_misses;
  }
  out.latency_p50 = percentile(latency, 0.5);
  out.latency_p99 = percentile(latency, 0.99);
  out.latency_max = percentile(latency, 1.0);
  out.solves = static_cast<int>(ms.size());
  if (ms.empty()) return out;
  for (const double m : ms) out.mean += m / static_cast<double>(ms.size());
  out.mean_iterations = iterations / static_cast<double>(ms.size());
  out.feedback_mean /= static_cast<double>(ms.size());
  out.p50 = percentile(ms, 0.5);
  out.p99 = percentile(ms, 0.99);
  out.max = percentile(ms, 1.0);
  out.warm_max = ms.size() > 1 ? *std::max_element(ms.begin() + 1, ms.end()) : 0.0;
  return out;
}

void validateRaceConfig(const RaceConfig& config, const std::string& source) {
  checkRanges(config, source);
  validateControllerSettings(config, source);
  withKeyPrefix("sim", [&] { sim::validateSimConfig(config.sim, source); });
  // The NMPC's period must fall on physics steps.
  const double steps = config.nmpc.control_period_s * config.sim.physics_rate_hz;
  if (std::abs(steps - std::round(steps)) > 1e-9) {
    throw InputError(source, 0, "nmpc.control_period_s", "must be a whole number of physics steps");
  }
}

ControllerSettings raceControllerSettings(const RaceConfig& config) {
  ControllerSettings settings = config;
  const LatencySettings& latency = config.latency;
  if (latency.mode == LatencyMode::kMeasured && latency.deadline_periods > 0.0) {
    const double deadline =
        latency.deadline_periods * config.nmpc.control_period_s / latency.cpu_scale;
    settings.ipopt.max_seconds = std::min(settings.ipopt.max_seconds, deadline);
  }
  return settings;
}

double footprintViolation(const Track& track, const KartParams& params, const Pose2& pose,
                          double s_hint) {
  const ChassisParams& c = params.chassis;
  const double c_yaw = std::cos(pose.yaw), s_yaw = std::sin(pose.yaw);
  double worst = 0.0;
  for (const double along : {c.footprint_front_m, -c.footprint_rear_m}) {
    for (const double across : {c.half_width_m, -c.half_width_m}) {
      const Pose2 corner{pose.x + along * c_yaw - across * s_yaw,
                         pose.y + along * s_yaw + across * c_yaw, pose.yaw};
      const FrenetPose f = track.toFrenet(corner, s_hint);
      worst = std::max({worst, f.e_y - track.widthLeft(f.s), -f.e_y - track.widthRight(f.s)});
    }
  }
  return worst;
}

RaceOutcome runRace(const Track& track, const KartParams& params, const RaceConfig& config,
                    int laps, const std::string& out_dir, const RaceHooks& hooks,
                    const std::string& source) {
  validateRaceConfig(config, source);
  if (laps < 1) throw InputError("--laps", 0, "", "must be at least 1");
  const auto begin = std::chrono::steady_clock::now();

  const std::optional<GpModelFile> gp = loadControllerModel(config);
  const MinCurvatureResult raceline = computeMinCurvatureLine(track, config.raceline);
  checkLineOffset(track, raceline.line, config.line_offset_m, source);
  // The footprint is the plant's: a CoG shifted by the mismatch moves it against the CoG.
  const KartParams plant = sim::plantParams(params, config.sim.mismatch);
  // The informed controller is the nominal one on the plant's own parameters (those of the
  // plant in force: it is built again when the plant changes).
  const bool informed = config.controller == ControllerKind::kInformed;
  KartParams model_params = informed ? plant : params;
  RaceConfig lap_config = config;
  auto lap = std::make_unique<ControllerStack>(
      track, raceline.line, model_params, raceControllerSettings(lap_config), gp ? &*gp : nullptr);
  int earlier_failures = 0;  // of the controllers of earlier laps
  int lap_index = 0;         // laps done when the controller was last built

  const CurveSample start = track.evaluate(0.0);
  sim::SimVehicle vehicle(params, config.sim, {{start.x, start.y, start.heading}, 0.0}, &track);

  RaceOutcome outcome;
  if (gp) outcome.gp_prior = std::string(enumName(gp->prior));
  outcome.laps_requested = laps;
  std::vector<std::string> horizon_rows;
  const double period = config.nmpc.control_period_s;
  const double max_time = laps * config.max_seconds_per_lap;
  LapCounter laps_counted(track);  // from the plant's true pose
  Eigen::Vector2d squared = Eigen::Vector2d::Zero(), squared_truth = Eigen::Vector2d::Zero();
  const AccelerationOutput coverage_bound =
      gp ? gpCoverageBound(*gp) : AccelerationOutput::Zero().eval();
  long covered = 0;
  // The last plan's vy and yaw rate one period ahead, if the solver made the last command.
  // (A flag beside the vector: GCC 12 misreads std::optional<Eigen::Vector2d> as uninitialised.)
  bool have_prediction = false;
  Eigen::Vector2d prediction = Eigen::Vector2d::Zero();
  int plant_phase = 0;
  // Per lap: squared one-step errors (measured, truth) and their count.
  struct LapSums {
    Eigen::Vector2d squared = Eigen::Vector2d::Zero(), squared_truth = Eigen::Vector2d::Zero();
    int count = 0;
    double max_violation = 0.0;
    int phase = 0;                 ///< the plant's at the lap's end (or the run's)
    double rear_grip_share = 1.0;  ///< the penalty's at the lap's end
  };
  std::vector<LapSums> lap_sums(1);
  // The tick's index: one period apart, more when a late command passed some.
  for (long k = 0; vehicle.status() == sim::SimStatus::kRunning; ++k) {
    throwIfInterrupted();
    const double now = static_cast<double>(k) * period;
    if (now > max_time || static_cast<int>(outcome.lap_times_s.size()) >= laps) break;
    // A latched safe stop ends the race once the kart stands still.
    if (lap->controller().safeStopLatched() && std::abs(vehicle.truth().vx) < 0.05) break;
    vehicle.waitUntil(now);
    if (vehicle.plantPhase() != plant_phase) {
      plant_phase = vehicle.plantPhase();
      outcome.plant_switches.push_back({now, plant_phase});
      if (informed) {  // it knows the plant: the one this phase ends in
        const sim::MismatchPhase& phase =
            config.sim.mismatch_schedule[static_cast<std::size_t>(plant_phase - 1)];
        model_params = sim::plantParams(params, phase.mismatch);
        const Command in_force = vehicle.command();
        earlier_failures += lap->controller().failures();
        lap = std::make_unique<ControllerStack>(track, raceline.line, model_params,
                                                raceControllerSettings(lap_config), nullptr);
        lap->controller().takeOver(in_force);
      }
    }
    const auto read_at = std::chrono::steady_clock::now();
    const Observation observation = vehicle.read();
    const sim::PlantState truth = vehicle.truth();  // at the tick, not when the command lands
    RaceLogRow row;
    LapSums& this_lap = lap_sums.back();
    if (have_prediction) {
      row.one_step_error = prediction - Eigen::Vector2d(observation.vy, observation.yaw_rate);
      row.one_step_error_truth = prediction - Eigen::Vector2d(truth.vy, truth.yaw_rate);
      squared += row.one_step_error->cwiseAbs2();
      squared_truth += row.one_step_error_truth->cwiseAbs2();
      this_lap.squared += row.one_step_error->cwiseAbs2();
      this_lap.squared_truth += row.one_step_error_truth->cwiseAbs2();
      ++this_lap.count;
      ++outcome.one_step_predictions;
    }
    NmpcStep step = lap->controller().step(observation);
    // A safe stop is never perturbed: it is what keeps a failing run from harm.
    if (hooks.perturb && step.source != CommandSource::kSafeStop) hooks.perturb(now, step.command);
    row.latency_ms =
        1e3 *
        chargedLatency(
            config.latency,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - read_at).count());
    // The plant runs on under the last command until this one arrives.
    const double arrival = now + 1e-3 * row.latency_ms;
    if (row.latency_ms > 0.0) vehicle.waitUntil(arrival);
    vehicle.send(step.command);
    if ((step.source == CommandSource::kSolver || step.source == CommandSource::kBackup) &&
        step.plan != nullptr) {
      for (int j = 0; j <= lap->ocp().intervals(); ++j) {
        const double s = step.frenet.s + lap->ocp().nodeOffset(j);
        const CurveSample c = track.evaluate(s);
        const double e_y = step.plan->x[j](kEy);
        const auto [lower, upper] = lap->ocp().trackBounds(s);
        // A point at lateral offset n from the centre line (left positive).
        const auto world = [&](double n) {
          return std::to_string(c.x - n * std::sin(c.heading)) + "," +
                 std::to_string(c.y + n * std::cos(c.heading));
        };
        horizon_rows.push_back(std::to_string(now) + "," + std::to_string(j) + "," + world(e_y) +
                               "," + world(upper) + "," + world(lower));
      }
    }
    if (gp && step.source == CommandSource::kSolver && step.plan != nullptr) {
      // Coverage, outside the step's timing: the primary OCP's node models are the plan's.
      const Ocp& ocp = lap->ocp();
      for (int j = 1; j < ocp.intervals(); ++j) {
        const AccelerationOutput deviation =
            ocp.intervalModel(lap->controller().data(), j)
                .standardDeviation(accelerationInputOf(step.plan->x[j]));
        covered += (deviation.array() <= coverage_bound.array()).all() ? 1 : 0;
        ++outcome.coverage_nodes;
      }
    }
    // The next solve's preparation, after the command is out (and after the coverage, which
    // reads this plan's node models).
    const NmpcPreparation preparation = lap->controller().prepare();
    const double prepare_seconds = preparation.seconds;
    // The next tick: the first period boundary at or after the command's arrival and, with
    // measured latency, the preparation's end.
    const double busy_until = arrival + chargedCompute(config.latency, prepare_seconds);
    const long next = std::max(k + 1, static_cast<long>(std::ceil(busy_until / period - 1e-9)));
    row.skipped_ticks = static_cast<int>(next - k - 1);
    outcome.skipped_ticks += row.skipped_ticks;
    // The plan's prediction is one period ahead: no check across skipped ticks.
    have_prediction = step.predicted_velocity.has_value() && row.skipped_ticks == 0;
    if (have_prediction) prediction = step.predicted_velocity->tail<2>();
    if (step.source == CommandSource::kFallback) ++outcome.fallbacks;
    if (step.source == CommandSource::kBackup) ++outcome.backups;
    if (step.rescued) ++outcome.rescues;

    // Progress and laps from the true pose.
    const Pose2 pose{truth.x, truth.y, truth.yaw};
    const bool new_lap = laps_counted.update(pose, now);
    if (new_lap) outcome.lap_times_s = laps_counted.lapTimes();

    row.time = now;
    row.measured = observation;
    row.frenet = step.frenet;
    row.progress_m = laps_counted.progress();
    row.command = step.command;
    row.source = step.source;
    if (step.solve_status) row.solve_status = std::string(toString(*step.solve_status));
    row.iterations = step.iterations + preparation.iterations;
    row.solve_ms = 1e3 * (step.solve_seconds + prepare_seconds);
    row.prepare_ms = 1e3 * prepare_seconds;
    row.feedback_ms = 1e3 * step.feedback_seconds;
    row.learn_ms = 1e3 * (step.learn_seconds + preparation.learn_seconds);
    row.max_slack_m = step.max_slack;
    row.footprint_violation_m =
        footprintViolation(track, plantNow(params, config.sim, now), pose, laps_counted.s());
    this_lap.max_violation = std::max(this_lap.max_violation, row.footprint_violation_m);
    this_lap.phase = plant_phase;
    this_lap.rear_grip_share = rearGripShareOf(*lap);
    if (new_lap) lap_sums.emplace_back();
    outcome.log.push_back(row);
    if (hooks.after_step) hooks.after_step(row, truth);

    // A new lap may bring new settings: rebuild the controller with them.
    const int laps_done = static_cast<int>(outcome.lap_times_s.size());
    if (hooks.before_lap && laps_done > lap_index && laps_done < laps) {
      lap_index = laps_done;
      hooks.before_lap(lap_index + 1, lap_config);
      validateRaceConfig(lap_config, "race config of lap " + std::to_string(lap_index + 1));
      earlier_failures += lap->controller().failures();
      lap = std::make_unique<ControllerStack>(track, raceline.line, model_params,
                                              raceControllerSettings(lap_config),
                                              gp ? &*gp : nullptr);
      lap->controller().takeOver(step.command);
    }
    k += row.skipped_ticks;
  }
  // The footprint between control steps: every row of the 100 Hz plant log.
  double hint = 0.0;
  for (const sim::SimLogRow& row : vehicle.log()) {
    const Pose2 pose{row.truth.x, row.truth.y, row.truth.yaw};
    hint = track.toFrenet(pose, hint).s;
    const KartParams& footprint =
        config.sim.mismatch_schedule.empty() ? plant : plantNow(params, config.sim, row.truth.time);
    outcome.max_track_violation_m =
        std::max(outcome.max_track_violation_m, footprintViolation(track, footprint, pose, hint));
  }
  for (std::size_t i = 0; i < lap_sums.size(); ++i) {
    const LapSums& sums = lap_sums[i];
    if (i == lap_sums.size() - 1 && sums.count == 0 && i > 0) break;  // none begun
    LapFigures figures;
    figures.lap = static_cast<int>(i) + 1;
    if (i < outcome.lap_times_s.size()) figures.time_s = outcome.lap_times_s[i];
    if (sums.count > 0) {
      figures.one_step_rmse = (sums.squared / sums.count).cwiseSqrt();
      figures.one_step_rmse_truth = (sums.squared_truth / sums.count).cwiseSqrt();
    }
    figures.predictions = sums.count;
    figures.max_violation_m = sums.max_violation;
    figures.plant_phase = sums.phase;
    figures.rear_grip_share = sums.rear_grip_share;
    outcome.laps.push_back(figures);
  }
  if (const GpIntervalModels* models = lap->intervalModels(); models && models->learning()) {
    OnlineFigures online;
    online.points_added = models->pointsAdded();
    online.points_forgotten = models->pointsForgotten();
    online.points_discounted = models->pointsDiscounted();
    if (const OnlineLearner* learner = lap->controller().learner()) {
      online.samples_offered = learner->samplesOffered();
      online.samples_dropped = learner->samplesDropped();
    }
    online.rear_grip_share = rearGripShareOf(*lap);
    outcome.online = online;
  }
  outcome.sim_log = vehicle.log();
  outcome.sim_status = std::string(sim::toString(vehicle.status()));
  outcome.safe_stop = lap->controller().safeStopLatched();
  outcome.solver_failures = earlier_failures + lap->controller().failures();
  outcome.sim_time_s = vehicle.time();
  if (outcome.one_step_predictions > 0) {
    outcome.one_step_rmse = (squared / outcome.one_step_predictions).cwiseSqrt();
    outcome.one_step_rmse_truth = (squared_truth / outcome.one_step_predictions).cwiseSqrt();
  }
  if (outcome.coverage_nodes > 0) {
    outcome.coverage = static_cast<double>(covered) / static_cast<double>(outcome.coverage_nodes);
  }
  outcome.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();

  if (!out_dir.empty()) {
    const std::filesystem::path out(out_dir);
    std::filesystem::create_directories(out);
    writeRaceLog((out / "log.csv").string(), outcome.log);
    writeFileAtomically((out / "horizon.csv").string(), [&](std::ostream& file) {
      file << "t,node,x,y,left_x,left_y,right_x,right_y\n";
      for (const std::string& line : horizon_rows) file << line << '\n';
    });
    sim::writeSimLog((out / "sim_log.csv").string(), outcome.sim_log);
    // What it raced on and with, so that the run can be drawn and redone on its own.
    writeFileAtomically((out / "track.csv").string(),
                        [&](std::ostream& file) { writeTrack(file, track); });
    writeFileAtomically((out / "reference.csv").string(), [&](std::ostream& file) {
      file << "s,x,y\n" << std::setprecision(10);
      const std::vector<Point2>& path = raceline.line.path();
      for (std::size_t i = 0; i < path.size(); ++i) {
        file << raceline.line.arcLengths()[i] << ',' << path[i].x << ',' << path[i].y << '\n';
      }
    });
    writeFileAtomically((out / "kart.yaml").string(),
                        [&](std::ostream& file) { file << configToYaml(params) << '\n'; });
    writeFileAtomically((out / "race_config.yaml").string(),
                        [&](std::ostream& file) { file << configToYaml(config) << '\n'; });
    writeFileAtomically((out / "summary.json").string(), [&](std::ostream& file) {
      file << summaryJson(outcome, track, config).dump(2) << '\n';
    });
  }
  return outcome;
}

}  // namespace kart::experiments
