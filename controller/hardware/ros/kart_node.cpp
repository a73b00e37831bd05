// kart_node: the controller on the real kart. It subscribes to the kart's state estimate and
// IMU, runs the NMPC (nominal or LbNMPC) behind the safety supervisor at the control rate,
// publishes the commands, and at shutdown writes its log (docs/hardware.md).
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
#include "controller/hardware/ros/ros_main.h"
#include "controller/hardware/ros/ros_vehicle.h"
#include "controller/hardware/safety_supervisor.h"
#include "controller/hardware/supervised_loop.h"
#include "tracks/min_curvature.h"

namespace kart {
namespace {

/// Everything the node needs.
struct NodeConfig {
  std::string track = "tracks/indoor180.csv";  ///< the track driven
  std::string kart;                            ///< kart parameter YAML; "": the built-in parameters
  std::string controller = "nominal";          ///< "nominal" or "gp"
  std::string gp_model;                        ///< the GP model file of the gp controller
  ControllerSettings control;
  MinCurvatureSettings raceline;
  SupervisorSettings supervisor;
  RosTopics topics;
  double duration_s = 0.0;  ///< > 0: stop after this long [s]; else at shutdown
  std::string log;          ///< the control-rate log (CSV), written at the end; "": none

  template <class Visitor>
  void visit(Visitor& v) {
    v("track", track, "track file");
    v("kart", kart, "kart parameter YAML; empty: the built-in parameters");
    v("controller", controller, "nominal or gp");
    v("gp_model", gp_model, "GP model file (kart-gp/1) of the gp controller");
    v("control", control, "the NMPC: solver, nmpc, ocp, rti, ipopt, gp, ...");
    v("raceline", raceline, "minimum-curvature reference line");
    v("supervisor", supervisor, "what the safety supervisor accepts and enforces");
    v("topics", topics, "");
    v("duration_s", duration_s, "> 0: stop after this long [s]");
    v("log", log, "control-rate log (CSV) written at the end; empty: none");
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
      << (s.deadline_missed ? 1 : 0);
  return out.str();
}

int runNode(const NodeConfig& config, const std::string& source) {
  if (config.controller != "nominal" && config.controller != "gp") {
    throw InputError(source, 0, "controller", "must be nominal or gp");
  }
  if (config.controller == "gp" && config.gp_model.empty()) {
    throw InputError(source, 0, "gp_model", "the gp controller needs a GP model file");
  }
  validateSupervisorSettings(config.supervisor, source + " (supervisor)");
  const Track track = loadTrack(config.track);
  const KartParams params = config.kart.empty() ? KartParams{} : loadKartParams(config.kart);
  std::optional<GpModelFile> gp;
  if (config.controller == "gp") gp = loadGpModel(config.gp_model);
  const ReferenceLine line = computeMinCurvatureLine(track, config.raceline).line;
  ControllerStack stack(track, line, params, config.control, gp ? &*gp : nullptr);

  ros::NodeHandle node;
  RosVehicle vehicle(node, config.topics);
  SafetySupervisor supervisor(config.supervisor, commandLimitsOf(params));
  SupervisedLoop loop(vehicle, stack.controller(), supervisor,
                      config.control.nmpc.control_period_s);
  std::vector<std::string> rows;
  const double begin = vehicle.time();
  ROS_INFO("kart_node: %s controller on %s at %.0f Hz", config.controller.c_str(),
           track.name().c_str(), 1.0 / loop.period());
  while (ros::ok() && (config.duration_s <= 0.0 || vehicle.time() - begin < config.duration_s)) {
    loop.run(vehicle.time() + 0.5, [&](const LoopStep& s) { rows.push_back(row(s)); });
  }
  const SupervisorEvents& e = supervisor.events();
  std::printf(
      "kart_node: %zu steps, %d deadline misses; observations accepted %d, not finite %d, out "
      "of range %d, not newer %d; safe commands: stale %d, solver failures %d, no command %d; "
      "clamped %d, rate limited %d; solver failures %d\n",
      rows.size(), loop.deadlineMisses(), e.accepted, e.not_finite, e.out_of_range, e.not_newer,
      e.stale_commands, e.failure_commands, e.no_command, e.clamped, e.rate_limited,
      e.solver_failures);
  if (!config.log.empty()) {
    writeFileAtomically(config.log, [&](std::ostream& out) {
      out << "t,verdict,observation_t,x,y,yaw,vx,vy,yaw_rate,ax,ay,acc,steer,tv,source,"
             "safe_reason,solver_failed,compute_ms,deadline_missed\n";
      for (const std::string& r : rows) out << r << '\n';
    });
  }
  return 0;
}

}  // namespace
}  // namespace kart

int main(int argc, char** argv) {
  return kart::rosNodeMain<kart::NodeConfig>(
      argc, argv, "kart_node", "kart_node: the NMPC on the kart, through ROS 1 (docs/hardware.md)",
      kart::runNode);
}
