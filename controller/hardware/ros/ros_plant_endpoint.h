#pragma once
// The kart's side of the adapter's topics: what the kart's state estimator and drive
// controller do. It publishes an Observation as nav_msgs/Odometry and sensor_msgs/Imu and
// hands on the commands that arrive. The simulator's ROS node stands in for the kart with
// it, so that the deployed node is tested end to end through a real roscore.

#include <ros/ros.h>

#include <mutex>
#include <optional>

#include "controller/hardware/ros/ros_vehicle.h"

namespace kart {

class RosPlantEndpoint {
 public:
  RosPlantEndpoint(ros::NodeHandle& node, const RosTopics& topics);

  /// Publishes the odometry (frame "map", child "base_link") and the IMU of `observation`,
  /// both stamped `stamp` [s, ROS time].
  void publish(const Observation& observation, double stamp);
  /// The latest command received since the last call, if any.
  std::optional<Command> takeCommand();
  int commandsReceived() const { return commands_; }

 private:
  std::string map_frame_, body_frame_;  ///< of the messages published
  ros::Publisher odometry_pub_, imu_pub_;
  ros::Subscriber command_sub_;
  std::mutex mutex_;
  std::optional<Command> pending_;
  int commands_ = 0;
};

}  // namespace kart
