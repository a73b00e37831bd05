// kart_sim_node: the Bullet simulator behind the real kart's topics, in real time, so that
// the deployed kart_node is tested end to end through a real roscore. It publishes the
// simulated sensors (odometry and IMU) at publish_rate_hz, applies the commands that
// arrive, counts laps, and can pause its odometry or corrupt it (NaN, out of range) for a
// while, to test the node's supervisor. At the end it writes a summary (JSON).
//
//   kart_sim_node --config sim_node.yaml [ROS remappings]

#include <ros/ros.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/input_error.h"
#include "controller/hardware/fault_injection.h"
#include "controller/hardware/ros/ros_main.h"
#include "controller/hardware/ros/ros_plant_endpoint.h"
#include "sim/sim_vehicle.h"
#include "tracks/lap_counter.h"
#include "tracks/track.h"

namespace kart {
namespace {

struct SimNodeConfig {
  std::string track = "tracks/indoor180.csv";
  std::string kart;  ///< kart parameter YAML; "": the built-in parameters
  sim::SimConfig sim;
  RosTopics topics;
  double publish_rate_hz = 100.0;  ///< odometry and IMU messages per second
  int laps = 1;                    ///< stop after this many laps
  double max_seconds = 120.0;      ///< stop after this much sim time [s]
  FaultWindow pause;               ///< no odometry at all (sim time)
  FaultWindow nan;                 ///< odometry with vy NaN
  FaultWindow out_of_range;        ///< odometry with vx 120 m/s
  std::string summary;             ///< the summary JSON written at the end; "": none
  std::string truth;  ///< the plant's true state at each odometry message (CSV); "": none

  template <class Visitor>
  void visit(Visitor& v) {
    v("track", track, "track file");
    v("kart", kart, "kart parameter YAML; empty: the built-in parameters");
    v("sim", sim, "");
    v("topics", topics, "");
    v("publish_rate_hz", publish_rate_hz, "odometry and IMU messages per second",
      Range::above(0, 1e4));
    v("laps", laps, "stop after this many laps");
    v("max_seconds", max_seconds, "stop after this much sim time [s]");
    v("pause", pause, "a window without odometry");
    v("nan", nan, "a window of odometry with vy NaN");
    v("out_of_range", out_of_range, "a window of odometry with vx 120 m/s");
    v("summary", summary, "summary JSON written at the end; empty: none");
    v("truth", truth, "the true state at each odometry message (CSV), written at the end");
  }
};

int runSimNode(const SimNodeConfig& config, const std::string& source) {
  checkRanges(config, source);
  sim::validateSimConfig(config.sim, source + " (sim)");
  const Track track = loadTrack(config.track);
  const KartParams params = config.kart.empty() ? KartParams{} : loadKartParams(config.kart);
  const CurveSample start = track.evaluate(0.0);
  sim::SimVehicle vehicle(params, config.sim, {{start.x, start.y, start.heading}, 0.0}, &track);
  ros::NodeHandle node;
  RosPlantEndpoint endpoint(node, config.topics);
  ros::WallDuration(0.5).sleep();  // let the subscribers connect

  const double t0 = ros::Time::now().toSec();
  const double period = 1.0 / config.publish_rate_hz;
  double pause_stamp = -1.0, resume_stamp = -1.0;  // ROS times the pause began and ended
  LapCounter laps(track);                          // from the plant's true pose
  int published = 0;
  std::ostringstream truth_rows;  // ROS time of the sim clock, the true velocities, accelerations
  truth_rows << std::fixed;
  for (int k = 0; ros::ok() && vehicle.status() == sim::SimStatus::kRunning; ++k) {
    const double t = k * period;
    if (t > config.max_seconds || static_cast<int>(laps.lapTimes().size()) >= config.laps) break;
    // Real time: the physics runs up to t, then waits for the wall clock to get there.
    vehicle.waitUntil(t);
    ros::Time::sleepUntil(ros::Time(t0 + t));
    if (const std::optional<Command> command = endpoint.takeCommand()) vehicle.send(*command);
    Observation o = vehicle.read();
    if (config.nan.active(t)) o.vy = std::numeric_limits<double>::quiet_NaN();
    if (config.out_of_range.active(t)) o.vx = 120.0;
    if (config.pause.active(t)) {
      // ROS time, not t0 + t: a simulator that fell behind real time withholds later.
      if (pause_stamp < 0.0) pause_stamp = ros::Time::now().toSec();
    } else {
      if (pause_stamp >= 0.0 && resume_stamp < 0.0) resume_stamp = ros::Time::now().toSec();
      endpoint.publish(o, t0 + o.time);
      ++published;
    }
    const sim::PlantState& truth = vehicle.truth();
    if (!config.truth.empty()) {
      truth_rows << std::setprecision(4) << t0 + vehicle.time() << std::setprecision(6) << ','
                 << truth.vx << ',' << truth.vy << ',' << truth.yaw_rate << ',' << truth.dvy_dt
                 << ',' << truth.dyaw_rate_dt << '\n';
    }
    if (laps.update({truth.x, truth.y, truth.yaw}, t)) {
      std::cout << "kart_sim_node: lap " << laps.lapTimes().size() << " in "
                << laps.lapTimes().back() << " s" << std::endl;
    }
  }
  const nlohmann::json summary = {{"laps_completed", laps.lapTimes().size()},
                                  {"lap_times_s", laps.lapTimes()},
                                  {"sim_status", std::string(sim::toString(vehicle.status()))},
                                  {"sim_time_s", vehicle.time()},
                                  {"messages_published", published},
                                  {"commands_received", endpoint.commandsReceived()},
                                  {"pause_stamp", pause_stamp},
                                  {"resume_stamp", resume_stamp},
                                  {"start_stamp", t0}};
  std::cout << "kart_sim_node: " << summary.dump() << std::endl;
  if (!config.truth.empty()) {
    writeFileAtomically(config.truth, [&](std::ostream& out) {
      out << "stamp,vx,vy,yaw_rate,dvy,dyaw_rate\n" << truth_rows.str();
    });
  }
  if (!config.summary.empty()) {
    writeFileAtomically(config.summary, [&](std::ostream& out) { out << summary.dump(2) << '\n'; });
  }
  return 0;
}

}  // namespace
}  // namespace kart

int main(int argc, char** argv) {
  return kart::rosNodeMain<kart::SimNodeConfig>(
      argc, argv, "kart_sim_node", "kart_sim_node: the simulated kart behind the kart's ROS topics",
      kart::runSimNode);
}
