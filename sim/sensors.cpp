#include "sim/sensors.h"

#include <cmath>

#include "tracks/track.h"

namespace kart::sim {
namespace {

std::array<double, 3> poseOf(const PlantState& s) { return {s.x, s.y, s.yaw}; }
std::array<double, 3> velocityOf(const PlantState& s) { return {s.vx, s.vy, s.yaw_rate}; }
std::array<double, 3> imuOf(const PlantState& s) { return {s.imu_ax, s.imu_ay, 0.0}; }

}  // namespace

SensorSuite::SensorSuite(const SensorConfig& config, double physics_rate_hz,
                         const PlantState& initial)
    : random_(static_cast<std::uint64_t>(config.seed)),
      pose_(makeStream(config.pose, physics_rate_hz)),
      velocity_(makeStream(config.velocity, physics_rate_hz)),
      imu_(makeStream(config.imu, physics_rate_hz)) {
  pose_.current = poseOf(initial);
  velocity_.current = velocityOf(initial);
  imu_.current = imuOf(initial);
}

SensorSuite::Stream SensorSuite::makeStream(const SensorChannelConfig& config,
                                            double physics_rate_hz) const {
  Stream stream;
  stream.config = config;
  stream.period_steps = std::max(1L, std::lround(physics_rate_hz / config.rate_hz));
  stream.latency_steps = std::lround(config.latency_s * physics_rate_hz);
  return stream;
}

void SensorSuite::sample(Stream& stream, const Values& truth, long step) {
  if (step % stream.period_steps == 0) {
    // Fields 0 and 1 are the stream's main quantities, field 2 its angle (yaw or yaw rate).
    Pending sample{step + stream.latency_steps, truth};
    const SensorChannelConfig& c = stream.config;
    for (int i = 0; i < 2; ++i) {
      sample.values[i] += c.bias;
      if (c.noise_std > 0.0) sample.values[i] += c.noise_std * normal_(random_);
    }
    sample.values[2] += c.angle_bias;
    if (c.angle_noise_std > 0.0) sample.values[2] += c.angle_noise_std * normal_(random_);
    stream.pending.push_back(sample);
  }
  while (!stream.pending.empty() && stream.pending.front().deliver_step <= step) {
    stream.current = stream.pending.front().values;
    stream.pending.pop_front();
  }
}

void SensorSuite::update(const PlantState& truth, long step) {
  sample(pose_, poseOf(truth), step);
  sample(velocity_, velocityOf(truth), step);
  sample(imu_, imuOf(truth), step);
}

Observation SensorSuite::observation(double time) const {
  Observation o;
  o.time = time;
  o.x = pose_.current[0];
  o.y = pose_.current[1];
  o.yaw = wrapAngle(pose_.current[2]);
  o.vx = velocity_.current[0];
  o.vy = velocity_.current[1];
  o.yaw_rate = velocity_.current[2];
  o.ax = imu_.current[0];
  o.ay = imu_.current[1];
  return o;
}

}  // namespace kart::sim
