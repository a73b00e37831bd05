#pragma once
// A race: the NMPC at 20 Hz against the simulated kart through the vehicle interface, for a
// number of laps, with its logs and summary (docs/formats.md). `kart race` runs one; the
// campaign (experiments/campaign.h) runs many.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/enum_names.h"
#include "common/range.h"
#include "controller/controller_stack.h"
#include "controller/gp_interval_models.h"
#include "controller/ipopt_solver.h"
#include "controller/nmpc.h"
#include "controller/ocp.h"
#include "controller/rti_solver.h"
#include "models/kart_params.h"
#include "sim/kart_plant.h"
#include "sim/sim_config.h"
#include "sim/sim_vehicle.h"
#include "tracks/min_curvature.h"
#include "tracks/track.h"

namespace kart::experiments {

/// How the simulator charges the controller for its compute time.
enum class LatencyMode : std::uint8_t {
  kZero,      ///< physics stands still while the controller computes (deterministic)
  kMeasured,  ///< the command reaches the plant the measured read-to-send wall time later
  kFixed,     ///< it reaches the plant a fixed time later
};

}  // namespace kart::experiments

namespace kart {
template <>
struct EnumNames<experiments::LatencyMode> {
  static constexpr std::pair<experiments::LatencyMode, std::string_view> kValues[] = {
      {experiments::LatencyMode::kZero, "zero"},
      {experiments::LatencyMode::kMeasured, "measured"},
      {experiments::LatencyMode::kFixed, "fixed"}};
};
}  // namespace kart

namespace kart::experiments {

/// The race's latency: when a command computed from the observation at tick t reaches the
/// plant. The plant applies it from the first physics step at or after t + latency, the last
/// command staying in force until then; a command that arrives after the next tick makes the
/// ticks it passed skipped (the next one is the first period boundary at or after it).
struct LatencySettings {
  LatencyMode mode = LatencyMode::kZero;
  double seconds = 0.0;    ///< kFixed: the latency [s]
  double cpu_scale = 1.0;  ///< kMeasured: the wall time times this (a slower computer) [-]
  /// kMeasured: a solve's deadline in control periods of charged time: Ipopt (the RTI's
  /// rescue, or the solver) stops within it (ipopt.max_seconds capped at this many periods
  /// over cpu_scale), as on the kart (kart_node's 0.1 s); 0: ipopt.max_seconds alone.
  double deadline_periods = 2.0;

  template <class Visitor>
  void visit(Visitor& v) {
    v("mode", mode,
      "zero (physics waits for the controller), measured (its wall time from read to send) or "
      "fixed (seconds)");
    v("seconds", seconds, "the fixed latency [s]", Range{0, 10});
    v("cpu_scale", cpu_scale, "measured times multiplied by this (a slower computer) [-]",
      Range::above(0, 1000));
    v("deadline_periods", deadline_periods,
      "measured: Ipopt stops within this many control periods of charged time; 0: no cap "
      "beyond ipopt.max_seconds [-]",
      Range{0, 100});
  }
};

/// Everything a race needs besides the track, the kart and the lap count: the controller's
/// settings (ControllerSettings, whose keys sit at the top level of a race config) and the
/// race's own.
struct RaceConfig : ControllerSettings {
  sim::SimConfig sim;
  MinCurvatureSettings raceline;       ///< the reference line, computed at the start
  double max_seconds_per_lap = 120.0;  ///< a run ends after laps x this of sim time
  LatencySettings latency;             ///< the controller's compute time charged to the plant

  template <class Visitor>
  void visit(Visitor& v) {
    ControllerSettings::visit(v);
    v("sim", sim, "");
    v("raceline", raceline, "minimum-curvature reference line");
    v("max_seconds_per_lap", max_seconds_per_lap, "the run ends after laps times this [s]",
      Range::above(0, 600));
    v("latency", latency, "when a command reaches the plant after its measurement");
  }
};

/// Throws InputError naming `source` and the field if the config makes no race.
void validateRaceConfig(const RaceConfig& config, const std::string& source);

/// The controller settings a race builds its controller with: `config`'s, with
/// ipopt.max_seconds capped at the deadline of config.latency (LatencySettings::
/// deadline_periods) when the race charges measured compute time.
ControllerSettings raceControllerSettings(const RaceConfig& config);

/// One control step of the race log.
struct RaceLogRow {
  double time = 0.0;
  Observation measured;
  FrenetPose frenet;        ///< of the measured pose
  double progress_m = 0.0;  ///< true distance along the centre line since the start
  Command command;
  CommandSource source = CommandSource::kLaunch;
  std::string solve_status;  ///< "" when the solver did not run
  int iterations = 0;
  /// The whole control step's optimisation (models, solver), its preparation of the next
  /// step's solve included [ms].
  double solve_ms = 0.0;
  double feedback_ms = 0.0;  ///< of that, the solver's part that needed the measurement [ms]
  /// Of that, the preparation after the command was sent (NmpcController::prepare) [ms].
  double prepare_ms = 0.0;
  double learn_ms = 0.0;  ///< of that, the online learning [ms]
  /// From the measurement to the command reaching the plant, as LatencySettings charged it
  /// (before the physics step's rounding up) [ms].
  double latency_ms = 0.0;
  int skipped_ticks = 0;  ///< control ticks passed while this step's command was on its way
  double max_slack_m = 0.0;
  double footprint_violation_m = 0.0;  ///< the footprint's distance past an edge, now
  /// The last step's one-period prediction minus this measurement (vy [m/s], yaw rate
  /// [rad/s]), when the last command came from a fresh plan.
  std::optional<Eigen::Vector2d> one_step_error;
  /// The same prediction minus the plant's true velocities.
  std::optional<Eigen::Vector2d> one_step_error_truth;
};

/// One lap's figures (laps counted from 1; the last may be unfinished).
struct LapFigures {
  int lap = 1;
  double time_s = 0.0;  ///< its lap time; 0 for an unfinished lap
  /// RMSE of the one-step prediction against the next measurement and against the truth:
  /// vy [m/s], yaw rate [rad/s], over the lap's predictions.
  Eigen::Vector2d one_step_rmse = Eigen::Vector2d::Zero();
  Eigen::Vector2d one_step_rmse_truth = Eigen::Vector2d::Zero();
  int predictions = 0;
  double max_violation_m = 0.0;  ///< the footprint past an edge, at the control steps
  int plant_phase = 0;           ///< the plant's mismatch phase at the lap's end
  /// The share of the rear grip the rear-grip penalty counted at the lap's end (the online
  /// estimate's, RearGripEstimate; 1 without one).
  double rear_grip_share = 1.0;
};

/// What the LbNMPC's online learning did over a race.
struct OnlineFigures {
  long points_added = 0;       ///< both outputs
  long points_forgotten = 0;   ///< both outputs
  long points_discounted = 0;  ///< discounts of a point (one point may have several), both
  long samples_offered = 0;
  long samples_dropped = 0;
  double rear_grip_share = 1.0;  ///< the online estimate's at the end (1 without one)
};

/// A change of the plant during the race (SimConfig::mismatch_schedule).
struct PlantSwitch {
  double time_s = 0.0;
  int phase = 0;
};

/// What a race gives.
struct RaceOutcome {
  std::vector<RaceLogRow> log;
  std::vector<double> lap_times_s;
  int laps_requested = 0;
  std::string gp_prior;    ///< the gp controller's model prior ("zero", "nominal"), else ""
  std::string sim_status;  ///< the plant's status at the end
  bool safe_stop = false;
  double max_track_violation_m = 0.0;
  int solver_failures = 0;
  int fallbacks = 0;
  int backups = 0;  ///< steps the gp controller's nominal backup planned (its solve failed)
  int rescues = 0;  ///< solves the solver's rescue made (Ipopt's exact Hessian; RTI's Ipopt)
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  /// RMSE of the one-step prediction against the next measurement: vy [m/s], yaw rate
  /// [rad/s] (the paper's RMSE_simulation, docs/method.md), and against the plant's truth.
  Eigen::Vector2d one_step_rmse = Eigen::Vector2d::Zero();
  Eigen::Vector2d one_step_rmse_truth = Eigen::Vector2d::Zero();
  int one_step_predictions = 0;
  /// The gp controller's coverage: the share of its plans' nodes 1..N-1 (over the steps
  /// it planned) where every output's posterior std is within gpCoverageBound, i.e. where
  /// the GP has data (docs/gp.md); 0 for the other controllers.
  double coverage = 0.0;
  long coverage_nodes = 0;  ///< the nodes counted
  std::vector<LapFigures> laps;
  std::optional<OnlineFigures> online;  ///< with gp.online.enabled
  std::vector<PlantSwitch> plant_switches;
  int skipped_ticks = 0;                ///< control ticks passed by late commands (LatencySettings)
  std::vector<sim::SimLogRow> sim_log;  ///< the plant's log (SimConfig::log_rate_hz)
};

/// Solve times of the control steps where the solver ran [ms].
struct SolveTimeStatistics {
  int solves = 0;
  double mean = 0.0, p50 = 0.0, p99 = 0.0, max = 0.0;
  /// The largest after the first solve: the first of a race starts cold (no plan to shift;
  /// up to cold_iterations SQP iterations), all later ones from the last plan.
  double warm_max = 0.0;
  double feedback_mean = 0.0, feedback_max = 0.0;  ///< of the feedback phases
  int deadline_misses = 0;                         ///< solves longer than the control period
  double mean_iterations = 0.0;
  /// The measurement-to-command latency the plant saw, over every control step [ms].
  double latency_mean = 0.0, latency_p50 = 0.0, latency_p99 = 0.0, latency_max = 0.0;
};

/// The solve-time statistics of a race log, against a control period [s].
SolveTimeStatistics solveTimeStatistics(const std::vector<RaceLogRow>& log,
                                        double control_period_s);

/// How far the kart's footprint (a rectangle from footprint_rear_m behind the CoG to
/// footprint_front_m ahead, half_width_m either side) sticks out past the track's edges at
/// `pose` [m] (0 inside). `s_hint` warm-starts the projections.
double footprintViolation(const Track& track, const KartParams& params, const Pose2& pose,
                          double s_hint);

/// Ways to drive other than racing (data collection): all optional.
struct RaceHooks {
  /// Called as lap `lap` (1-based) begins, from the second lap on: may change the NMPC,
  /// OCP, Ipopt and line settings of that lap (the controller is rebuilt with them).
  std::function<void(int lap, RaceConfig& config)> before_lap;
  /// Called on every command but a safe stop before it is sent, with the time [s].
  std::function<void(double time, Command& command)> perturb;
  /// Called after every control step with its log row and the plant's true state.
  std::function<void(const RaceLogRow& row, const sim::PlantState& truth)> after_step;
};

/// Races `laps` laps on `track` with the NMPC of config.controller and config.solver, writing
/// DIR/log.csv, DIR/horizon.csv, DIR/sim_log.csv and DIR/summary.json into `out_dir` (if not
/// empty). A bad config throws InputError naming `source`, the config's file or name.
RaceOutcome runRace(const Track& track, const KartParams& params, const RaceConfig& config,
                    int laps, const std::string& out_dir, const RaceHooks& hooks = {},
                    const std::string& source = "race config");

}  // namespace kart::experiments
