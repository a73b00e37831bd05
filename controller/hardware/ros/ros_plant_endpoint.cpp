#include "controller/hardware/ros/ros_plant_endpoint.h"

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Float64MultiArray.h>

#include <cmath>

namespace kart {

RosPlantEndpoint::RosPlantEndpoint(ros::NodeHandle& node, const RosTopics& topics)
    : map_frame_(topics.map_frame), body_frame_(topics.body_frame) {
  odometry_pub_ = node.advertise<nav_msgs::Odometry>(topics.odometry, 10);
  imu_pub_ = node.advertise<sensor_msgs::Imu>(topics.imu, 10);
  command_sub_ = node.subscribe<std_msgs::Float64MultiArray>(
      topics.command, 10, [this](const std_msgs::Float64MultiArray::ConstPtr& m) {
        if (m->data.size() != 3) return;  // not a kart command: ignored
        const std::lock_guard<std::mutex> lock(mutex_);
        pending_ = Command{m->data[0], m->data[1], m->data[2]};
        ++commands_;
      });
}

void RosPlantEndpoint::publish(const Observation& o, double stamp) {
  nav_msgs::Odometry odometry;
  odometry.header.stamp = ros::Time(stamp);
  odometry.header.frame_id = map_frame_;
  odometry.child_frame_id = body_frame_;
  odometry.pose.pose.position.x = o.x;
  odometry.pose.pose.position.y = o.y;
  odometry.pose.pose.orientation.w = std::cos(0.5 * o.yaw);
  odometry.pose.pose.orientation.z = std::sin(0.5 * o.yaw);
  odometry.twist.twist.linear.x = o.vx;
  odometry.twist.twist.linear.y = o.vy;
  odometry.twist.twist.angular.z = o.yaw_rate;
  odometry_pub_.publish(odometry);
  sensor_msgs::Imu imu;
  imu.header = odometry.header;
  imu.header.frame_id = body_frame_;
  imu.orientation_covariance[0] = -1.0;  // no orientation estimate
  imu.angular_velocity.z = o.yaw_rate;
  imu.linear_acceleration.x = o.ax;
  imu.linear_acceleration.y = o.ay;
  imu_pub_.publish(imu);
}

std::optional<Command> RosPlantEndpoint::takeCommand() {
  ros::spinOnce();
  const std::lock_guard<std::mutex> lock(mutex_);
  std::optional<Command> command = pending_;
  pending_.reset();
  return command;
}

}  // namespace kart
