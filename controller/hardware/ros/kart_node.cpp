// kart_node: the controller on the real kart. It subscribes to the kart's state estimate and
// IMU, runs the NMPC (nominal or LbNMPC) behind the safety supervisor at the control rate,
// publishes the commands, and at shutdown writes its log and the data set `kart train`
// reads (docs/hardware.md). In record mode it drives nothing: it records the observations
// with the commands someone else drives with (a driver's), for the GP's training.
//
//   kart_node --config node.yaml [ROS remappings]

#include <ros/ros.h>

#include <cstdio>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <vector>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/input_error.h"
#include "controller/controller_stack.h"
#include "controller/hardware/dataset_recorder.h"
#include "controller/hardware/fault_injection.h"
#include "controller/hardware/realtime.h"
#include "controller/hardware/ros/ros_main.h"
#include "controller/hardware/ros/ros_vehicle.h"
#include "controller/hardware/safety_supervisor.h"
#include "controller/hardware/supervised_loop.h"
#include "tracks/min_curvature.h"

namespace kart {
namespace {

/// Faults the node injects into itself, for tests of the supervisor.
struct NodeFaults {
  /// The OCP solver fails in this window, in seconds after the first accepted observation.
  FaultWindow solver_failure;

  template <class Visitor>
  void visit(Visitor& v) {
    v("solver_failure", solver_failure,
      "the solver fails in this window [s after the first accepted observation]; for tests");
  }
};

/// What the node does.
enum class NodeMode {
  kDrive,   ///< the NMPC drives
  kRecord,  ///< it only records: the commands heard on the command topic (a driver's) are the data
            ///< set's
};

}  // namespace

template <>
struct EnumNames<NodeMode> {
  static constexpr std::pair<NodeMode, std::string_view> kValues[] = {
      {NodeMode::kDrive, "drive"}, {NodeMode::kRecord, "record"}};
};

namespace {

/// Everything the node needs: the controller's settings (ControllerSettings, whose keys sit
/// at the top level, as in a race config) and the node's own.
struct NodeConfig : ControllerSettings {
  NodeMode mode = NodeMode::kDrive;
  std::string track = "tracks/indoor180.csv";  ///< the track driven
  std::string kart;                            ///< kart parameter YAML; "": the built-in parameters
  MinCurvatureSettings raceline;
  SupervisorSettings supervisor;
  RosTopics topics;
  double duration_s = 0.0;  ///< > 0: stop after this long [s]; else at shutdown
  std::string log;          ///< the control-rate log (CSV), written at the end; "": none
  std::string dataset;      ///< the data set (CSV, `kart train`'s), written at the end; "": none
  RecorderSettings recorder;
  RealtimeSettings realtime;
  NodeFaults faults;

  NodeConfig() {
    // On the kart the solver's time cap bounds how long the loop can block: the RTI's Ipopt
    // rescue (or Ipopt itself) stops within two 50 ms periods, as the supervisor's own
    // reaction does, and the supervisor takes a failed solve from there. (The race's 5 s cap
    // let one rescue run 3 s through ROS, the kart off the track; a 30 ms cap made every
    // rescue after a paused estimate fail, the kart safe-stopped off the track.)
    ipopt.max_seconds = 0.1;
    // Learning while driving (off unless gp.online.enabled) starts an update only while the
    // step has used less than half the 50 ms period.
    gp.online.max_step_ms = 25.0;
    // Nor does the speed cap rise with what it learns: on the kart, exploring faster than the
    // data is a driver's choice (gp.online.speed_margin_m_per_s).
    gp.online.speed_margin_m_per_s = 0.0;
  }

  template <class Visitor>
  void visit(Visitor& v) {
    v("mode", mode, "drive (the NMPC drives) or record (records the commands heard)");
    v("track", track, "track file");
    v("kart", kart, "kart parameter YAML; empty: the built-in parameters");
    ControllerSettings::visit(v);
    v("raceline", raceline, "minimum-curvature reference line");
    v("supervisor", supervisor, "what the safety supervisor accepts and enforces");
    v("topics", topics, "");
    v("duration_s", duration_s, "> 0: stop after this long [s]");
    v("log", log, "control-rate log (CSV) written at the end; empty: none");
    v("dataset", dataset, "the data set kart train reads (CSV), written at the end; empty: none");
    v("recorder", recorder, "how the observations become the data set");
    v("realtime", realtime, "scheduling of the control loop's thread");
    v("faults", faults, "faults injected on purpose (tests of the supervisor)");
  }
};

std::string row(const LoopStep& s) {
  std::ostringstream out;
  // Times are ROS times (about 1.8e9 s): fixed decimals, not significant digits.
  out << std::fixed << std::setprecision(4) << s.time << ',' << static_cast<int>(s.verdict) << ',';
  if (s.observation) {
    const Observation& o = *s.observation;
    out << o.time << std::defaultfloat << std::setprecision(8) << ',' << o.x << ',' << o.y << ','
        << o.yaw << ',' << o.vx << ',' << o.vy << ',' << o.yaw_rate << ',' << o.ax << ',' << o.ay
        << ',';
  } else {
    out << ",,,,,,,,,";
  }
  out << std::defaultfloat << std::setprecision(8);
  out << s.sent.acc << ',' << s.sent.steer << ',' << s.sent.tv << ','
      << (s.nmpc ? std::string(toString(s.nmpc->source)) : std::string("none")) << ','
      << toString(s.reason) << ',' << (s.solver_failed ? 1 : 0) << ',' << s.compute_s * 1e3 << ','
      << (s.deadline_missed ? 1 : 0) << ',' << s.latency_s * 1e3;
  return out.str();
}

/// The log's header, for row().
constexpr const char* kLogHeader =
    "t,verdict,observation_t,x,y,yaw,vx,vy,yaw_rate,ax,ay,acc,steer,tv,source,safe_reason,"
    "solver_failed,compute_ms,deadline_missed,latency_ms";

/// Whether the node goes on: ROS is up and the configured duration since `begin` [s] is not
/// over.
bool goingOn(const NodeConfig& config, const RosVehicle& vehicle, double begin) {
  return ros::ok() && (config.duration_s <= 0.0 || vehicle.time() - begin < config.duration_s);
}

/// Drives with the NMPC behind the supervisor until the duration or shutdown; each step is
/// logged and each newly accepted observation recorded with the commands in force.
int drive(const NodeConfig& config, const Track& track, const KartParams& params,
          RosVehicle& vehicle, SafetySupervisor& supervisor, DatasetRecorder& recorder,
          std::vector<std::string>& rows) {
  const std::optional<GpModelFile> gp = loadControllerModel(config);
  const ReferenceLine line = computeMinCurvatureLine(track, config.raceline).line;
  std::optional<double> first_accepted;  // ROS time
  ControllerStack::SolverWrapper inject;
  if (config.faults.solver_failure.start_s >= 0.0) {
    inject = [&](std::unique_ptr<OcpSolver> inner) -> std::unique_ptr<OcpSolver> {
      return std::make_unique<FaultInjectingSolver>(std::move(inner), [&] {
        return first_accepted &&
               config.faults.solver_failure.active(vehicle.time() - *first_accepted);
      });
    };
    ROS_WARN("kart_node: solver failures injected from %.2f s for %.2f s",
             config.faults.solver_failure.start_s, config.faults.solver_failure.duration_s);
  }
  ControllerStack stack(track, line, params, config, gp ? &*gp : nullptr, inject);
  SupervisedLoop loop(vehicle, stack.controller(), supervisor, config.nmpc.control_period_s);
  const std::string scheduling = applyRealtimeSettings(config.realtime);
  ROS_INFO("kart_node: %s controller on %s at %.0f Hz, %s",
           std::string(enumName(config.controller)).c_str(), track.name().c_str(),
           1.0 / loop.period(), scheduling.c_str());
  const double begin = vehicle.time();
  Command in_force;  // sent at the previous step
  while (goingOn(config, vehicle, begin)) {
    loop.run(vehicle.time() + 0.5, [&](const LoopStep& s) {
      rows.push_back(row(s));
      if (s.verdict == ObservationVerdict::kAccepted && s.observation && !first_accepted) {
        first_accepted = s.observation->time;
      }
      recorder.offer(s.verdict, s.observation, in_force);
      in_force = s.sent;
    });
  }
  if (const GpIntervalModels* models = stack.intervalModels(); models && models->learning()) {
    const OnlineLearner* learner = stack.controller().learner();
    // (stdout, as the exit summary: ROS's log may be shut down by now)
    std::printf(
        "kart_node: learnt online: %ld points added, %ld forgotten; %ld samples "
        "offered, %ld dropped (no time left in their periods)\n",
        models->pointsAdded(), models->pointsForgotten(), learner ? learner->samplesOffered() : 0L,
        learner ? learner->samplesDropped() : 0L);
  }
  return loop.deadlineMisses();
}

/// Records the observations with the commands heard on the command topic, at the control
/// rate, until the duration or shutdown.
void record(const NodeConfig& config, RosVehicle& vehicle, SafetySupervisor& supervisor,
            DatasetRecorder& recorder, std::vector<std::string>& rows) {
  const double period = config.nmpc.control_period_s;
  const std::string scheduling = applyRealtimeSettings(config.realtime);
  ROS_INFO("kart_node: recording at %.0f Hz, %s", 1.0 / period, scheduling.c_str());
  const double begin = vehicle.time();
  std::optional<double> last_tick;
  while (goingOn(config, vehicle, begin)) {
    runOnTicks(vehicle, period, &last_tick, vehicle.time() + 0.5, [&] {
      LoopStep s;
      s.time = vehicle.time();
      s.verdict = supervisor.offer(vehicle.read());
      const std::optional<Command> heard = vehicle.heardCommand();
      if (heard) s.sent = *heard;
      if (s.verdict == ObservationVerdict::kAccepted) s.observation = supervisor.fresh(s.time);
      recorder.offer(s.verdict, s.observation, heard);
      rows.push_back(row(s));
    });
  }
}

int runNode(const NodeConfig& config, const std::string& source) {
  if (config.controller == ControllerKind::kInformed) {
    throw InputError(source, 0, "controller",
                     "must be nominal or gp: the real kart's parameters are not known");
  }
  validateControllerSettings(config, source);
  validateSupervisorSettings(config.supervisor, source + " (supervisor)");
  validateRecorderSettings(config.recorder, source + " (recorder)");
  validateRealtimeSettings(config.realtime, source + " (realtime)");
  if (config.ipopt.max_seconds > 2.0 * config.nmpc.control_period_s) {
    ROS_WARN(
        "kart_node: ipopt.max_seconds %.3f s is more than two control periods: a solve may "
        "block the loop that long",
        config.ipopt.max_seconds);
  }
  const Track track = loadTrack(config.track);
  const KartParams params = config.kart.empty() ? KartParams{} : loadKartParams(config.kart);

  ros::NodeHandle node;
  const bool driving = config.mode == NodeMode::kDrive;
  RosVehicle vehicle(node, config.topics,
                     driving ? RosVehicle::Role::kDrive : RosVehicle::Role::kListen);
  SafetySupervisor supervisor(config.supervisor, commandLimitsOf(params));
  DatasetRecorder recorder(track, config.nmpc.control_period_s, config.recorder);
  std::vector<std::string> rows;
  int deadline_misses = 0;
  if (driving) {
    deadline_misses = drive(config, track, params, vehicle, supervisor, recorder, rows);
  } else {
    record(config, vehicle, supervisor, recorder, rows);
  }
  const SupervisorEvents& e = supervisor.events();
  const std::vector<DataSample> dataset = recorder.dataset();
  std::printf(
      "kart_node: %zu steps, %d deadline misses; observations accepted %d, not finite %d, out "
      "of range %d, not newer %d; safe commands: stale %d, solver failures %d, no command %d; "
      "clamped %d, rate limited %d; solver failures %d; wrong frame %d; data set %zu samples "
      "in %d stretches\n",
      rows.size(), deadline_misses, e.accepted, e.not_finite, e.out_of_range, e.not_newer,
      e.stale_commands, e.failure_commands, e.no_command, e.clamped, e.rate_limited,
      e.solver_failures, vehicle.wrongFrameMessages(), dataset.size(), recorder.stretches());
  if (!config.log.empty()) {
    writeFileAtomically(config.log, [&](std::ostream& out) {
      out << kLogHeader << '\n';
      for (const std::string& r : rows) out << r << '\n';
    });
  }
  if (!config.dataset.empty()) writeDataset(config.dataset, dataset, /*with_truth=*/false);
  return 0;
}

}  // namespace
}  // namespace kart

int main(int argc, char** argv) {
  return kart::rosNodeMain<kart::NodeConfig>(
      argc, argv, "kart_node", "kart_node: the NMPC on the kart, through ROS 1 (docs/hardware.md)",
      kart::runNode);
}
