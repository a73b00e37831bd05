#pragma once
// The kart's sensors: each stream samples the plant's true state on its own schedule, adds
// a bias and Gaussian noise from one seeded generator, and delivers the sample after its
// latency. The observation is the freshest delivered sample of each stream.

#include <array>
#include <deque>
#include <random>

#include "controller/vehicle_interface.h"
#include "sim/kart_plant.h"
#include "sim/sim_config.h"

namespace kart::sim {

/// Pose, velocity and IMU streams of one kart.
class SensorSuite {
 public:
  /// Streams at `config`'s rates on a physics clock of `physics_rate_hz`; every stream
  /// starts out holding the noise-free `initial` state (an initialised estimator).
  SensorSuite(const SensorConfig& config, double physics_rate_hz, const PlantState& initial);

  /// Takes the samples due at physics step `step` (the state `truth` after it) and delivers
  /// those whose latency has passed.
  void update(const PlantState& truth, long step);

  /// The freshest delivered sample of each stream, stamped `time` [s].
  Observation observation(double time) const;

 private:
  using Values = std::array<double, 3>;
  struct Pending {
    long deliver_step = 0;
    Values values{};
  };
  struct Stream {
    SensorChannelConfig config;
    long period_steps = 1;
    long latency_steps = 0;
    std::deque<Pending> pending;
    Values current{};
  };

  Stream makeStream(const SensorChannelConfig& config, double physics_rate_hz) const;
  void sample(Stream& stream, const Values& truth, long step);

  std::mt19937_64 random_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Stream pose_;
  Stream velocity_;
  Stream imu_;
};

}  // namespace kart::sim
