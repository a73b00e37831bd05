#pragma once
// The real kart behind the vehicle interface, through ROS 1: the state estimate arrives as
// nav_msgs/Odometry, the IMU as sensor_msgs/Imu, and commands leave as a
// std_msgs/Float64MultiArray [acc, steer, tv] (docs/hardware.md has the mapping). The
// latest message of each is kept; read() combines them into one Observation stamped with
// the odometry's time. Messages in frames other than the configured ones are dropped and
// counted.

#include <ros/ros.h>

#include <mutex>
#include <optional>
#include <string>

#include "controller/vehicle_interface.h"

namespace kart {

/// Topics of the adapter (the kart's, in the YAML config of the node).
struct RosTopics {
  std::string odometry = "/kart/odometry";  ///< nav_msgs/Odometry: pose (map), twist (body)
  std::string imu = "/kart/imu";            ///< sensor_msgs/Imu: linear acceleration (body)
  std::string command = "/kart/command";    ///< std_msgs/Float64MultiArray: acc, steer, tv
  /// The frames the messages must be in (empty: any): the odometry's header.frame_id
  /// (its pose's) and child_frame_id (its twist's), and the IMU's header.frame_id.
  std::string map_frame = "map";
  std::string body_frame = "base_link";

  template <class Visitor>
  void visit(Visitor& v) {
    v("odometry", odometry, "nav_msgs/Odometry: x, y, yaw (map frame), vx, vy, yaw rate (body)");
    v("imu", imu, "sensor_msgs/Imu: ax, ay (body frame, at the CoG)");
    v("command", command, "std_msgs/Float64MultiArray out: [acc m/s^2, steer rad, tv m/s^2]");
    v("map_frame", map_frame, "the odometry's header.frame_id; empty: any");
    v("body_frame", body_frame, "the odometry's child_frame_id and the IMU's frame_id; empty: any");
  }
};

/// Yaw [rad] of a unit quaternion (w, x, y, z) about the world's z axis.
double yawOfQuaternion(double w, double x, double y, double z);

/// The ROS vehicle. Its clock is ROS time (wall time without /use_sim_time).
class RosVehicle final : public VehicleInterface {
 public:
  /// kDrive: publishes commands. kListen: publishes nothing and hears the commands someone
  /// else drives with on the command topic (a driver's inputs, as the kart reports them).
  enum class Role { kDrive, kListen };

  RosVehicle(ros::NodeHandle& node, const RosTopics& topics, Role role = Role::kDrive);

  /// The latest odometry and IMU as one observation; before any odometry, an observation
  /// stamped -infinity (which the supervisor never takes as fresh).
  Observation read() override;
  /// Publishes `command`; throws std::logic_error for a listening vehicle.
  void send(const Command& command) override;
  double time() const override;
  /// Sleeps (handling messages) until ROS time reaches `t`, or ROS shuts down.
  void waitUntil(double t) override;

  int odometryMessages() const { return odometry_messages_; }
  /// Messages dropped because their frames were not the configured ones.
  int wrongFrameMessages() const { return wrong_frame_messages_; }
  /// kListen: the latest command heard on the command topic, if any yet.
  std::optional<Command> heardCommand();

 private:
  Role role_;
  ros::Subscriber odometry_sub_, imu_sub_, command_sub_;
  ros::Publisher command_pub_;
  std::mutex mutex_;
  std::optional<Observation> latest_;  ///< from the odometry, ax/ay from the IMU
  double ax_ = 0.0, ay_ = 0.0;
  std::optional<Command> heard_;
  int odometry_messages_ = 0;
  int wrong_frame_messages_ = 0;
};

}  // namespace kart
