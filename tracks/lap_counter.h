#pragma once
// Laps of a closed track counted from successive poses: the distance driven along the
// centre line (unwrapped over laps), and a lap each time it passes a multiple of the
// track's length. The race and the simulator's ROS node count laps with it.

#include <vector>

#include "tracks/track.h"

namespace kart {

class LapCounter {
 public:
  /// Holds a reference to `track`, which must outlive it; the kart starts at s = 0.
  explicit LapCounter(const Track& track) : track_(track) {}

  /// Moves on to `pose` at time `t` [s]; true if that completed a lap.
  bool update(const Pose2& pose, double t) {
    const double previous_s = frenet_.s;
    frenet_ = track_.toFrenet(pose, previous_s);
    progress_ += track_.centreLine().arcDistance(previous_s, frenet_.s);
    if (progress_ < static_cast<double>(lap_times_.size() + 1) * track_.length()) return false;
    lap_times_.push_back(t - lap_start_);
    lap_start_ = t;
    return true;
  }

  /// Distance driven along the centre line since the start [m].
  double progress() const { return progress_; }
  /// Arc length of the last pose [m], in [0, length).
  double s() const { return frenet_.s; }
  /// The last pose in Frenet coordinates.
  const FrenetPose& frenet() const { return frenet_; }
  /// The completed laps' times [s].
  const std::vector<double>& lapTimes() const { return lap_times_; }

 private:
  const Track& track_;
  double progress_ = 0.0;
  FrenetPose frenet_;
  double lap_start_ = 0.0;
  std::vector<double> lap_times_;
};

}  // namespace kart
