#pragma once
// The NMPC loop: from an observation to a command, once per control period. It projects
// the observation to Frenet coordinates, builds the OCP's initial state (the commands in
// force are states), warm-starts the solver from the last plan moved on by the distance
// travelled (and lets per-interval models such as the local GPs adapt to that guess), and
// sends the plan's commands one control period ahead. Below the OCP's speed
// bound a launch rule drives, while the OCP is solved at every tick (the plans not applied)
// so that the NMPC takes over from a converged plan; a failed solve falls back on the last
// good plan, and too many failures in a row latch a safe stop.

#include <cstdint>
#include <optional>
#include <string_view>

#include "common/range.h"
#include "controller/ocp_solver.h"
#include "controller/online_learner.h"
#include "controller/vehicle_interface.h"
#include "models/kart_params.h"
#include "tracks/track.h"

namespace kart {

/// Settings of the NMPC loop (the OCP's own settings are OcpSettings).
struct NmpcSettings {
  double control_period_s = 0.05;     ///< 20 Hz, the paper's rate
  int max_consecutive_failures = 5;   ///< then a safe stop
  double launch_speed_m_per_s = 3.0;  ///< the launch rule drives below this speed
  double launch_acceleration_mps2 = 1.5;
  double launch_offset_gain = 0.3;           ///< steer per metre of e_y [rad/m]
  double launch_heading_gain = 1.0;          ///< steer per radian of e_psi [-]
  double safe_stop_deceleration_mps2 = 3.0;  ///< braking of the safe stop
  /// Whether the OCP is solved during the launch too, its plans not applied: each launch
  /// tick warm-starts from the last (the first from the OCP's cold start), so every tick
  /// costs what a control step costs, and the NMPC takes over from a plan some 40 solves
  /// have refined, not from one long cold solve at the handover (docs/controller.md).
  bool launch_warm_up = true;
  /// A solve stopped at its iteration cap is still used if its point violates no constraint
  /// by more than this (as RTI uses every iterate): only its optimality is unproven.
  double unconverged_violation_max = 1e-4;
  /// A solve prepared for an arc length (prepare()) is used only if the measurement is
  /// within this of it; otherwise the step prepares again from the measurement [m].
  double prepared_distance_tolerance_m = 0.25;

  template <class Visitor>
  void visit(Visitor& v) {
    v("control_period_s", control_period_s, "control period [s] (paper: 0.05)", Range{0.001, 1});
    v("max_consecutive_failures", max_consecutive_failures,
      "failed solves in a row before a safe stop", Range{0, 1000});
    v("launch_speed_m_per_s", launch_speed_m_per_s,
      "below this the launch rule drives (the OCP needs vx >= vx_min) [m/s]", Range{0, 50});
    v("launch_acceleration_mps2", launch_acceleration_mps2, "launch acceleration [m/s^2]",
      Range::above(0, 50));
    v("launch_offset_gain", launch_offset_gain, "launch steering per metre of e_y [rad/m]",
      Range{0, 100});
    v("launch_heading_gain", launch_heading_gain, "launch steering per radian of e_psi [-]",
      Range{0, 100});
    v("safe_stop_deceleration_mps2", safe_stop_deceleration_mps2, "safe-stop braking [m/s^2]",
      Range::above(0, 50));
    v("launch_warm_up", launch_warm_up,
      "solve the OCP during the launch too (not applied), each tick warm-started");
    v("unconverged_violation_max", unconverged_violation_max,
      "an iteration-capped solve this feasible is still used", Range{0, 100});
    v("prepared_distance_tolerance_m", prepared_distance_tolerance_m,
      "a prepared solve is used if the measurement is this close to its arc length [m]",
      Range{0, 100});
  }
};

/// Throws InputError naming `source` and the field for settings that make no controller.
void validateNmpcSettings(const NmpcSettings& settings, const std::string& source);

/// Who produced a command.
enum class CommandSource : std::uint8_t {
  kSolver,    ///< a fresh OCP solution
  kLaunch,    ///< the launch rule (below the launch speed; a solve may have warmed up)
  kBackup,    ///< a fresh plan of the backup OCP (the primary's solve failed)
  kFallback,  ///< the last good plan, moved on (the solve failed)
  kSafeStop,  ///< brake, hold the steering (too many failures, or no plan to fall back on)
};

/// The source as a word for logs ("solver", "launch", "backup", "fallback", "safe_stop").
std::string_view toString(CommandSource source);

/// What one control step did.
struct NmpcStep {
  Command command;
  CommandSource source = CommandSource::kLaunch;
  /// Set when the solver ran (also for a launch step's warm-up solve, whose plan is not
  /// applied).
  std::optional<SolveStatus> solve_status;
  int iterations = 0;
  /// The step's optimisation: the OCP's preparation (the GPs' neighbour
  /// update), the solve, and the online learning if on [s].
  double solve_seconds = 0.0;
  double learn_seconds = 0.0;           ///< of that, the online learning [s]
  double feedback_seconds = 0.0;        ///< of that, the solver's feedback phase [s]
  bool rescued = false;                 ///< the solver needed its rescue for this plan
  FrenetPose frenet;                    ///< of the observation
  double max_slack = 0.0;               ///< largest |eta| of the plan [m]
  const OcpTrajectory* plan = nullptr;  ///< the plan in force (valid until the next step)
  /// With a fresh plan: the model's prediction of vx, vy, yaw rate one control period on
  /// (Ocp::predict from the measured state), to hold against the next measurement.
  std::optional<Eigen::Vector3d> predicted_velocity;
};

/// What one preparation phase (NmpcController::prepare) did.
struct NmpcPreparation {
  double seconds = 0.0;        ///< its wall time, the learning included [s]
  double learn_seconds = 0.0;  ///< of that, the online learning [s]
  int iterations = 0;          ///< the last step's further SQP iterations it ran
  bool prepared = false;       ///< a solve was prepared for the next step
};

/// The NMPC controller of one run. Not thread-safe.
class NmpcController {
 public:
  /// Holds references to `ocp` and `solver`, which must outlive it, and the data of its
  /// solves (ocp.createData(), prepared before every solve).
  NmpcController(const NmpcSettings& settings, const Ocp& ocp, OcpSolver& solver,
                 const KartParams& params);

  /// The command for the observation `observation` (made at its time stamp). After a
  /// prepare() whose arc length the observation is near, only the solver's feedback phase
  /// runs; otherwise the whole step.
  NmpcStep step(const Observation& observation);
  /// The preparation phase, run after step()'s command is sent and before the next
  /// observation: the solver's further iterations of the step's problem (the RTI's SQP
  /// iterations after its first QP), the online learning of the step's sample (once
  /// prepare() is in use, step() leaves it here), the plan shifted by the distance it
  /// travels in one control period, the OCP prepared around it (the GPs' neighbour sets)
  /// and the solver's preparation (the RTI's linearisation). Nothing is prepared without a
  /// plan to start from, or after a safe stop.
  NmpcPreparation prepare();
  /// Steps whose solve the last prepare() had prepared.
  long preparedSteps() const { return prepared_steps_; }

  /// Takes over a kart already moving under `in_force` (the commands are OCP states).
  void takeOver(const Command& in_force) { last_command_ = in_force; }

  /// Plans with `ocp` and `solver` (e.g. the nominal model's, for a learned primary) in a
  /// step whose primary solve fails, from the same warm start; both must outlive this and
  /// `ocp` must have the primary's grid. A backup plan counts the primary's failure but not
  /// towards the safe stop, and the next step warm-starts the primary from it. A primary
  /// plan whose slack takes the kart past the track's edge (more than the bounds'
  /// track_margin_m) is also planned again by the backup, whose plan is driven if it leaves
  /// the track less (not a failure).
  void setBackup(const Ocp& ocp, OcpSolver& solver) {
    backup_ocp_ = &ocp;
    backup_data_ = ocp.createData();
    backup_solver_ = &solver;
  }
  /// Steps the backup planned.
  int backups() const { return backups_; }

  /// Learns online with `learner` (which must outlive this): every step, once its command
  /// is known, hands it the observation and the commands in force at it.
  void setLearner(OnlineLearner& learner) { learner_ = &learner; }
  const OnlineLearner* learner() const { return learner_; }
  OnlineLearner* learner() { return learner_; }

  /// Failures so far, in a row, and whether the safe stop is latched.
  int failures() const { return failures_; }
  int consecutiveFailures() const { return consecutive_failures_; }
  bool safeStopLatched() const { return safe_stop_; }
  const NmpcSettings& settings() const { return settings_; }
  /// The data of the primary OCP's solves, as the last step or prepare() left it.
  const OcpData& data() const { return data_; }

 private:
  Command launchCommand(const FrenetPose& frenet) const;
  Command safeStopCommand() const;
  /// The plan's commands `t` seconds after its start.
  Command planCommand(const OcpTrajectory& plan, double t) const;

  NmpcSettings settings_;
  const Ocp& ocp_;
  OcpData data_;  ///< of ocp_'s solves
  OcpSolver& solver_;
  CommandLimits limits_;
  double wheelbase_;
  double map_linear_;
  Command last_command_;
  std::optional<double> last_s_;            ///< unwrapped progress of the last step [m]
  std::optional<OcpSolution> last_good_;    ///< the last good solution applied
  double last_good_time_ = 0.0;             ///< the observation time it was made for
  std::optional<double> previous_solve_s_;  ///< s0 of the solution warm starts come from
  /// The solution warm starts come from (also a launch warm-up's).
  std::optional<OcpSolution> previous_;
  /// The warm start prepare() made and the solver prepared, for the unwrapped arc length
  /// prepared_s_ (the solver's preparation is valid only while this is unchanged).
  OcpSolution prepared_;
  bool have_prepared_ = false;  ///< prepared_ holds the next step's warm start
  double prepared_s_ = 0.0;
  OcpSolution shifted_;  ///< the warm start of a step prepare() did not prepare
  /// The results of the solves of a step that the solver does not hold itself.
  SolveResult primary_result_, backup_result_;
  bool prepared_by_solver_ = false;  ///< the solver has a preparation phase and it ran
  long prepared_steps_ = 0;
  /// The last step solved a prepared problem whose further iterations the solver left for
  /// prepare() (OcpSolver::refinePrepared), at this s0.
  bool refine_pending_ = false;
  double refine_s0_ = 0.0;
  /// Whether prepare() is being called: the learning then moves there, out of the step.
  bool two_phase_ = false;
  struct Sample {
    Observation observation;
    Command in_force;
  };
  std::optional<Sample> pending_sample_;  ///< for prepare() to learn
  const Ocp* backup_ocp_ = nullptr;
  std::optional<OcpData> backup_data_;  ///< of the backup's solves
  OcpSolver* backup_solver_ = nullptr;
  OnlineLearner* learner_ = nullptr;
  int failures_ = 0;
  int consecutive_failures_ = 0;
  int backups_ = 0;
  bool safe_stop_ = false;
};

}  // namespace kart
