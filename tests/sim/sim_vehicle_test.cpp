// The simulator behind the vehicle interface: determinism, the safe-command rule, sensors
// (rates, latency, noise) and the statuses that end a run.

#include "sim/sim_vehicle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "sim/open_loop.h"
#include "tests/test_util/temporary_path.h"
#include "tests/tracks/track_fixtures.h"

namespace kart::sim {
namespace {

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A slalom with throttle and braking, long enough to exercise every part of the plant.
CommandSchedule slalom() {
  CommandSchedule schedule;
  for (int i = 0; i <= 40; ++i) {
    const double t = 0.25 * i;
    schedule.rows.push_back({t, {i < 20 ? 1.5 : -1.0, 0.15 * std::sin(0.8 * t), 0.3}});
  }
  return schedule;
}

std::string logOfRun(const SimConfig& config, const std::string& name) {
  SimVehicle vehicle(KartParams{}, config, {{0.0, 0.0, 0.0}, 3.0});
  playSchedule(vehicle, slalom());
  const std::string path = test::temporaryPath(name);
  writeSimLog(path, vehicle.log());
  std::string text = readFile(path);
  std::filesystem::remove(path);
  return text;
}

SimConfig noisyConfig(int seed) {
  SimConfig config;
  config.sensors.seed = seed;
  config.sensors.pose.noise_std = 0.02;
  config.sensors.pose.angle_noise_std = 0.005;
  config.sensors.velocity.noise_std = 0.05;
  config.sensors.imu.noise_std = 0.2;
  return config;
}

TEST(SimVehicle, SameConfigAndSeedGiveTheSameLogBitForBit) {
  const std::string first = logOfRun(noisyConfig(7), "kart_sim_a.csv");
  const std::string second = logOfRun(noisyConfig(7), "kart_sim_b.csv");
  EXPECT_GT(first.size(), 10000u);
  EXPECT_EQ(first, second);
}

TEST(SimVehicle, DifferentSeedsDifferWhenNoiseIsOnAndNotWhenOff) {
  EXPECT_NE(logOfRun(noisyConfig(7), "kart_sim_c.csv"), logOfRun(noisyConfig(8), "kart_sim_d.csv"));
  SimConfig quiet_a, quiet_b;
  quiet_a.sensors.seed = 7;
  quiet_b.sensors.seed = 8;
  EXPECT_EQ(logOfRun(quiet_a, "kart_sim_e.csv"), logOfRun(quiet_b, "kart_sim_f.csv"));
}

TEST(SimVehicle, LogHasTheDocumentedColumnsAtItsRate) {
  SimVehicle vehicle(KartParams{}, SimConfig{}, {{0.0, 0.0, 0.0}, 0.0});
  vehicle.waitUntil(2.0);
  ASSERT_EQ(vehicle.log().size(), 201u);  // 100 Hz, the start included
  EXPECT_NEAR(vehicle.log()[100].truth.time, 1.0, 1e-12);
  const auto& columns = simLogColumns();
  for (const char* name : {"t", "x", "y", "yaw", "vx", "vy", "yaw_rate", "ax", "ay", "fz_front",
                           "alpha_rear_left", "true_dvy_dt", "true_dyaw_rate_dt"}) {
    EXPECT_NE(std::find(columns.begin(), columns.end(), name), columns.end()) << name;
  }
}

TEST(SimVehicle, ClampsOutOfRangeCommandsAndCountsThem) {
  const KartParams params;
  SimVehicle vehicle(params, SimConfig{}, {{0.0, 0.0, 0.0}, 0.0});
  vehicle.send({10.0, -3.0, 0.5});
  EXPECT_EQ(vehicle.command().acc, params.drive.max_acceleration_cmd_mps2);
  EXPECT_EQ(vehicle.command().steer, -params.steering.column_max_rad);
  EXPECT_EQ(vehicle.command().tv, 0.5);
  vehicle.send({1.0, 0.1, 0.0});
  EXPECT_EQ(vehicle.commandCounts().clamped, 1);
  EXPECT_EQ(vehicle.commandCounts().accepted, 1);
  EXPECT_EQ(vehicle.commandCounts().rejected, 0);
}

TEST(SimVehicle, RejectsNonFiniteCommandsAndHoldsThePreviousOne) {
  SimVehicle vehicle(KartParams{}, SimConfig{}, {{0.0, 0.0, 0.0}, 2.0});
  vehicle.send({1.0, 0.1, 0.2});
  vehicle.waitUntil(0.5);
  vehicle.send({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0});
  vehicle.send({0.0, std::numeric_limits<double>::infinity(), 0.0});
  EXPECT_EQ(vehicle.command().acc, 1.0);
  EXPECT_EQ(vehicle.command().steer, 0.1);
  EXPECT_EQ(vehicle.command().tv, 0.2);
  EXPECT_EQ(vehicle.commandCounts().rejected, 2);
  vehicle.waitUntil(1.0);
  EXPECT_EQ(vehicle.status(), SimStatus::kRunning);
  EXPECT_TRUE(isFinite(vehicle.read()));
  EXPECT_EQ(vehicle.log().back().command.acc, 1.0);  // the held command is what was logged
}

TEST(SimVehicle, SensorsSampleAtTheirRatesAndDeliverAfterTheirLatency) {
  SimConfig config;
  config.sensors.pose.rate_hz = 20.0;
  config.sensors.velocity.latency_s = 0.1;
  SimVehicle vehicle(KartParams{}, config, {{0.0, 0.0, 0.0}, 0.0});
  vehicle.send({1.5, 0.0, 0.0});
  vehicle.waitUntil(2.0);
  // The pose was sampled at t = 2.00 s, the last multiple of 50 ms.
  EXPECT_EQ(vehicle.read().x, vehicle.truth().x);
  vehicle.waitUntil(2.03);
  EXPECT_LT(vehicle.read().x, vehicle.truth().x);
  // The velocity reads as the truth 0.1 s ago: 1.5 m/s^2 * 0.1 s slower.
  EXPECT_NEAR(vehicle.truth().vx - vehicle.read().vx, 0.15, 0.01);
  EXPECT_NEAR(vehicle.read().time, 2.03, 1e-9);
}

TEST(SimVehicle, NoiseHasTheConfiguredSpread) {
  SimConfig config = noisyConfig(3);
  config.sensors.imu.bias = 0.1;
  SimVehicle vehicle(KartParams{}, config, {{0.0, 0.0, 0.0}, 0.0});
  double sum = 0.0, sum_squares = 0.0;
  int n = 0;
  for (int i = 1; i <= 4000; ++i) {
    vehicle.waitUntil(0.005 * i);  // every IMU sample, the kart at rest
    const double error = vehicle.read().ax - vehicle.truth().imu_ax;
    sum += error;
    sum_squares += error * error;
    ++n;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.1, 0.02);
  EXPECT_NEAR(std::sqrt(sum_squares / n - mean * mean), 0.2, 0.01);
}

TEST(SimVehicle, RollOverEndsTheRunWithAStatus) {
  KartParams tall;
  tall.chassis.cog_height_m = 0.9;  // far above the tipping limit of a three-wheeler
  SimConfig config;
  config.body.half_height_m = 0.5;
  config.mismatch.tyre_front_peak_scale = 1.6;
  config.mismatch.tyre_rear_peak_scale = 1.6;
  SimVehicle vehicle(tall, config, {{0.0, 0.0, 0.0}, 7.0});
  vehicle.send({0.0, 0.4, 0.0});
  vehicle.waitUntil(10.0);
  EXPECT_EQ(vehicle.status(), SimStatus::kRolledOver);
  EXPECT_LT(vehicle.statusTime(), 10.0);
  const double stopped = vehicle.time();
  vehicle.waitUntil(12.0);  // time no longer advances
  EXPECT_EQ(vehicle.time(), stopped);
  EXPECT_EQ(toString(vehicle.status()), "rolled_over");
}

TEST(SimVehicle, LeavingTheTrackEndsTheRunWithAStatus) {
  const Track track("circle", test::circlePoints(20.0, 200, 3.0, 3.0));
  // Tangent to the centre line at (20, 0), driving straight on: the kart leaves outwards.
  SimVehicle vehicle(KartParams{}, SimConfig{}, {{20.0, 0.0, M_PI / 2.0}, 6.0}, &track);
  vehicle.waitUntil(10.0);
  EXPECT_EQ(vehicle.status(), SimStatus::kOffTrack);
  const Observation last = vehicle.read();
  EXPECT_GT(std::hypot(last.x, last.y), 20.0 + 3.0 + SimConfig{}.termination.off_track_margin_m);
  EXPECT_LT(std::hypot(last.x, last.y), 20.0 + 3.0 + 1.0);
}

TEST(SimVehicle, PhysicsBlowUpEndsTheRunWithAStatusInsteadOfACrash) {
  SimConfig config;
  config.physics_rate_hz = 100.0;  // the lowest rate allowed: too coarse for the stiffest springs
  config.log_rate_hz = 100.0;
  config.sensors.pose.rate_hz = config.sensors.velocity.rate_hz = config.sensors.imu.rate_hz =
      100.0;
  config.suspension.stiffness_front_n_per_m = config.suspension.stiffness_rear_n_per_m = 1e7;
  config.termination.max_tilt_rad = 3.15;  // let it diverge rather than tip over
  SimVehicle vehicle(KartParams{}, config, {{0.0, 0.0, 0.0}, 0.0});
  vehicle.waitUntil(1000.0);  // the suspension launches the kart into the air
  EXPECT_EQ(vehicle.status(), SimStatus::kDiverged);
  EXPECT_EQ(toString(vehicle.status()), "diverged");
  EXPECT_LT(vehicle.time(), 1000.0);
}

}  // namespace
}  // namespace kart::sim
