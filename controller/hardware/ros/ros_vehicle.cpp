#include "controller/hardware/ros/ros_vehicle.h"

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Float64MultiArray.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace kart {

double yawOfQuaternion(double w, double x, double y, double z) {
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

namespace {

/// `frame` is `expected`, or any frame is.
bool frameIs(const std::string& frame, const std::string& expected) {
  return expected.empty() || frame == expected;
}

}  // namespace

RosVehicle::RosVehicle(ros::NodeHandle& node, const RosTopics& topics, Role role) : role_(role) {
  odometry_sub_ = node.subscribe<nav_msgs::Odometry>(
      topics.odometry, 1, [this, topics](const nav_msgs::Odometry::ConstPtr& m) {
        if (!frameIs(m->header.frame_id, topics.map_frame) ||
            !frameIs(m->child_frame_id, topics.body_frame)) {
          const std::lock_guard<std::mutex> lock(mutex_);
          ++wrong_frame_messages_;
          return;
        }
        Observation o;
        o.time = m->header.stamp.toSec();
        o.x = m->pose.pose.position.x;
        o.y = m->pose.pose.position.y;
        const auto& q = m->pose.pose.orientation;
        o.yaw = yawOfQuaternion(q.w, q.x, q.y, q.z);
        o.vx = m->twist.twist.linear.x;
        o.vy = m->twist.twist.linear.y;
        o.yaw_rate = m->twist.twist.angular.z;
        const std::lock_guard<std::mutex> lock(mutex_);
        latest_ = o;
        ++odometry_messages_;
      });
  imu_sub_ = node.subscribe<sensor_msgs::Imu>(
      topics.imu, 1, [this, topics](const sensor_msgs::Imu::ConstPtr& m) {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (!frameIs(m->header.frame_id, topics.body_frame)) {
          ++wrong_frame_messages_;
          return;
        }
        ax_ = m->linear_acceleration.x;
        ay_ = m->linear_acceleration.y;
      });
  if (role == Role::kDrive) {
    command_pub_ = node.advertise<std_msgs::Float64MultiArray>(topics.command, 1);
    return;
  }
  command_sub_ = node.subscribe<std_msgs::Float64MultiArray>(
      topics.command, 1, [this](const std_msgs::Float64MultiArray::ConstPtr& m) {
        if (m->data.size() != 3) return;  // not the [acc, steer, tv] contract
        const std::lock_guard<std::mutex> lock(mutex_);
        heard_ = Command{m->data[0], m->data[1], m->data[2]};
      });
}

std::optional<Command> RosVehicle::heardCommand() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return heard_;
}

Observation RosVehicle::read() {
  ros::spinOnce();
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!latest_) {
    Observation none;
    none.time = -std::numeric_limits<double>::infinity();
    return none;
  }
  Observation o = *latest_;
  o.ax = ax_;
  o.ay = ay_;
  return o;
}

void RosVehicle::send(const Command& command) {
  if (role_ != Role::kDrive) {
    throw std::logic_error("RosVehicle: a listening vehicle sends nothing");
  }
  std_msgs::Float64MultiArray message;
  message.layout.dim.resize(1);
  message.layout.dim[0].label = "acc,steer,tv";
  message.layout.dim[0].size = 3;
  message.layout.dim[0].stride = 3;
  message.data = {command.acc, command.steer, command.tv};
  command_pub_.publish(message);
}

double RosVehicle::time() const { return ros::Time::now().toSec(); }

void RosVehicle::waitUntil(double t) {
  while (ros::ok()) {
    ros::spinOnce();
    const double left = t - time();
    if (left <= 0.0) return;
    ros::WallDuration(std::min(left, 0.001)).sleep();
  }
}

}  // namespace kart
