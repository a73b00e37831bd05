// The plant against physics that can be worked out by hand: static loads, straight-line
// acceleration, coasting, steady-state cornering, the grip limit and torque vectoring.

#include "sim/kart_plant.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

namespace kart::sim {
namespace {

constexpr double kG = 9.81;

/// Runs the plant with `command` held until `until` [s], calling `each` after every step.
template <class Each>
void hold(KartPlant& plant, const Command& command, double until, Each each) {
  plant.setCommand(command);
  while (plant.state().time < until - 0.5 * plant.stepSeconds()) {
    plant.step();
    each(plant.state());
  }
}

void hold(KartPlant& plant, const Command& command, double until) {
  hold(plant, command, until, [](const PlantState&) {});
}

/// Radius [m] of the least-squares circle through the points (Kasa fit).
double fittedRadius(const std::vector<Eigen::Vector2d>& points) {
  Eigen::MatrixXd a(points.size(), 3);
  Eigen::VectorXd b(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    a.row(i) << points[i].x(), points[i].y(), 1.0;
    b(i) = points[i].squaredNorm();
  }
  const Eigen::Vector3d p = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d centre(0.5 * p(0), 0.5 * p(1));
  return std::sqrt(p(2) + centre.squaredNorm());
}

SimConfig noMismatch() {
  SimConfig config;
  config.mismatch = MismatchConfig{1.0, 1.0, 1.0, 1.0, 1.0, 0.0};
  return config;
}

TEST(KartPlant, SettlesAtRestWithTheStaticLoadSplit) {
  const KartParams params;
  KartPlant plant(params, SimConfig{}, {{0.0, 0.0, 0.0}, 0.0});
  hold(plant, {}, 3.0);
  const PlantState& s = plant.state();
  const double weight = params.chassis.mass_kg * kG;
  const double front = weight * params.chassis.cog_to_rear_m / params.wheelbase();
  const double rear = weight * params.chassis.cog_to_front_m / params.wheelbase();
  EXPECT_NEAR(s.wheels[kFront].normal_load_n / front, 1.0, 0.02);
  EXPECT_NEAR((s.wheels[kRearLeft].normal_load_n + s.wheels[kRearRight].normal_load_n) / rear, 1.0,
              0.02);
  EXPECT_NEAR(s.z, params.chassis.cog_height_m, 1e-3);
  EXPECT_NEAR(std::hypot(s.vx, s.vy), 0.0, 1e-4);
  EXPECT_NEAR(s.imu_az, kG, 1e-3);
  EXPECT_NEAR(s.x, 0.0, 1e-4);
}

TEST(KartPlant, TracksAStepOfCommandedAccelerationAfterTheActuatorLag) {
  KartPlant plant(KartParams{}, SimConfig{}, {{0.0, 0.0, 0.0}, 0.0});
  double worst_error = 0.0;
  hold(plant, {1.5, 0.0, 0.0}, 4.0, [&](const PlantState& s) {
    if (s.time > 0.5) worst_error = std::max(worst_error, std::abs(s.dvx_dt - 1.5));
  });
  EXPECT_LT(worst_error, 0.1);
  EXPECT_NEAR(plant.state().vx, 1.5 * 4.0, 0.25);  // the lag costs a little speed
  EXPECT_NEAR(plant.state().yaw, 0.0, 1e-6);
  EXPECT_NEAR(plant.state().y, 0.0, 1e-4);
}

TEST(KartPlant, FollowsTheMaximumAccelerationCurveWhenMoreIsAsked) {
  // The published curve a_max(v) dips below the largest command (2 m/s^2) between about 2
  // and 7.5 m/s (its minimum, 1.82 m/s^2, is near 5.8 m/s): ask for 2 m/s^2 there.
  const KartParams params;
  const double asked = params.drive.max_acceleration_cmd_mps2;
  KartPlant plant(params, SimConfig{}, {{0.0, 0.0, 0.0}, 4.0});
  int checked = 0;
  hold(plant, {asked, 0.0, 0.0}, 1.8, [&](const PlantState& s) {
    const double limit = maxForwardAcceleration(plant.params(), s.vx);
    if (s.time < 0.3 || limit > asked - 0.1) return;
    EXPECT_NEAR(s.dvx_dt, limit, 0.1) << "at t = " << s.time << ", vx = " << s.vx;
    ++checked;
  });
  EXPECT_GT(checked, 1000);
}

TEST(KartPlant, CoastingWithoutTorqueNeverGainsSpeedAndLosesWhatResistanceTakes) {
  SimConfig config;
  config.actuators.acceleration_tracking = false;  // torque = m acc r / 2 = 0
  const KartParams params;
  KartPlant plant(params, config, {{0.0, 0.0, 0.0}, 10.0});
  double previous = plant.state().vx;
  double largest_gain = 0.0;
  hold(plant, {}, 10.0, [&](const PlantState& s) {
    largest_gain = std::max(largest_gain, s.vx - previous);
    previous = s.vx;
    EXPECT_EQ(s.motor_torque_left_nm, 0.0);
  });
  EXPECT_LE(largest_gain, 1e-9);
  // By hand: m_eff dv/dt = -(C_rr m g + 1/2 rho CdA v^2), m_eff counting the wheels' spin
  // inertia, integrated with RK4.
  const KartParams& plant_params = plant.params();
  const double m = plant_params.chassis.mass_kg;
  const double m_eff =
      m + config.tyre.wheel_inertia_front_kgm2 / std::pow(plant_params.wheels.radius_front_m, 2) +
      2.0 * config.tyre.wheel_inertia_rear_kgm2 / std::pow(plant_params.wheels.radius_rear_m, 2);
  auto deceleration = [&](double v) {
    return -(config.tyre.rolling_resistance * m * kG +
             0.5 * config.aero.air_density_kg_per_m3 * config.aero.drag_area_m2 * v * v) /
           m_eff;
  };
  double v = 10.0;
  const double h = 1e-3;
  for (int i = 0; i < 10000; ++i) {
    const double k1 = deceleration(v), k2 = deceleration(v + 0.5 * h * k1);
    const double k3 = deceleration(v + 0.5 * h * k2), k4 = deceleration(v + h * k3);
    v += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  EXPECT_NEAR(plant.state().vx, v, 0.01 * (10.0 - v));
}

TEST(KartPlant, HoldsSpeedWhenTheMotorControllerTracksZeroAcceleration) {
  KartPlant plant(KartParams{}, SimConfig{}, {{0.0, 0.0, 0.0}, 8.0});
  hold(plant, {}, 5.0);
  EXPECT_NEAR(plant.state().vx, 8.0, 0.05);
}

TEST(KartPlant, BrakesToAStandstillAndStays) {
  const KartParams params;
  KartPlant plant(params, SimConfig{}, {{0.0, 0.0, 0.0}, 8.0});
  double worst_error = 0.0;
  hold(plant, {-params.drive.max_braking_mps2, 0.0, 0.0}, 4.0, [&](const PlantState& s) {
    if (s.time > 0.6 && s.vx > 1.0) {
      worst_error = std::max(worst_error, std::abs(s.dvx_dt + params.drive.max_braking_mps2));
    }
  });
  EXPECT_LT(worst_error, 0.2);
  EXPECT_NEAR(plant.state().vx, 0.0, 1e-3);
  const double stopped_at = plant.state().x;
  hold(plant, {-params.drive.max_braking_mps2, 0.0, 0.0}, 6.0);
  EXPECT_NEAR(plant.state().x, stopped_at, 1e-3);  // never rolls back
}

TEST(KartPlant, SteadyStateCircleMatchesTheDrivenRadius) {
  KartPlant plant(KartParams{}, SimConfig{}, {{0.0, 0.0, 0.0}, 5.0});
  hold(plant, {0.0, 0.1, 0.0}, 8.0);  // settle
  std::vector<Eigen::Vector2d> path;
  double vx = 0.0, yaw_rate = 0.0, ay = 0.0, imu_ay = 0.0, roll = 0.0;
  int n = 0;
  hold(plant, {0.0, 0.1, 0.0}, 20.0, [&](const PlantState& s) {
    path.emplace_back(s.x, s.y);
    vx += s.vx;
    yaw_rate += s.yaw_rate;
    ay += s.ay;
    imu_ay += s.imu_ay;
    roll += s.roll;
    ++n;
  });
  vx /= n, yaw_rate /= n, ay /= n, imu_ay /= n, roll /= n;
  const double radius = fittedRadius(path);
  EXPECT_NEAR(yaw_rate / (vx / radius), 1.0, 0.02);
  EXPECT_NEAR(ay / (vx * vx / radius), 1.0, 0.02);
  // The IMU sits on the rolled chassis: it also feels gravity's share g sin(roll).
  EXPECT_NEAR(imu_ay, ay + kG * std::sin(roll), 0.02 * ay);
  EXPECT_GT(roll, 0.0);  // a left turn rolls the chassis to the right (left side up)
  // The kart oversteers (front cornering stiffness above the rear's), so it turns tighter
  // than the kinematic L / delta.
  const double delta = plant.state().wheel_angle_rad;
  EXPECT_LT(radius, KartParams{}.wheelbase() / delta);
  EXPECT_GT(radius, 0.5 * KartParams{}.wheelbase() / delta);
}

TEST(KartPlant, SlowSteeringRampSaturatesNearTheFrictionLimit) {
  const SimConfig config = noMismatch();
  const KartParams params;
  KartPlant plant(params, config, {{0.0, 0.0, 0.0}, 7.0});
  double peak_ay = 0.0;
  long steps = 0, steps_with_lifted_wheel = 0;
  // Ramp the column at 0.01 rad/s; the motor controller holds acc = 0.
  for (double t = 0.0; t < 25.0 && std::abs(plant.state().vy) < 3.0; t += 0.01) {
    hold(plant, {0.0, std::min(0.01 * t, params.steering.column_max_rad), 0.0}, t + 0.01,
         [&](const PlantState& s) {
           peak_ay = std::max(peak_ay, s.ay);
           ++steps;
           for (const WheelState& w : s.wheels) {
             if (!w.in_contact || w.normal_load_n <= 0.0) {
               ++steps_with_lifted_wheel;
               break;
             }
           }
         });
  }
  // Each axle gives at most D per unit of the mass it carries, so the kart's limit is
  // min(D_front, D_rear) = 7.3 m/s^2 (0.74 g) with the published MPC set. The set's shape
  // (C near 1) reaches D only at very large slip, and the unloaded inner rear wheel, which
  // also drives, gives up first: the ramp ends in a spin at about 0.85 of that limit.
  const double limit = std::min(params.tyre_front.d, params.tyre_rear.d);
  EXPECT_GT(peak_ay, 0.8 * limit);
  EXPECT_LT(peak_ay, 1.05 * limit);
  EXPECT_LT(static_cast<double>(steps_with_lifted_wheel), 0.01 * static_cast<double>(steps));
}

TEST(KartPlant, PositiveTorqueVectoringTurnsCounterClockwise) {
  for (const double tv : {1.0, -1.0}) {
    KartPlant plant(KartParams{}, SimConfig{}, {{0.0, 0.0, 0.0}, 4.0});
    hold(plant, {0.0, 0.0, tv}, 1.0);
    EXPECT_GT(tv * plant.state().yaw_rate, 0.05) << "tv = " << tv;
    EXPECT_GT(tv * (plant.state().motor_torque_right_nm - plant.state().motor_torque_left_nm), 0.0);
  }
}

TEST(KartPlant, SlipStaysBoundedFromStandstillToFifteenMetresPerSecond) {
  KartPlant plant(KartParams{}, SimConfig{}, {{0.0, 0.0, 0.0}, 0.0});
  double max_speed = 0.0;
  auto check = [&](const PlantState& s) {
    max_speed = std::max(max_speed, s.vx);
    for (const WheelState& w : s.wheels) {
      ASSERT_TRUE(std::isfinite(w.slip_angle_rad) && std::isfinite(w.slip_ratio));
      ASSERT_LT(std::abs(w.slip_angle_rad), 1.5);
      ASSERT_LE(std::abs(w.slip_ratio), 1.0);
    }
  };
  hold(plant, {2.0, 0.0, 0.0}, 20.0, check);   // from rest to top speed
  hold(plant, {0.0, 0.02, 0.3}, 22.0, check);  // a gentle turn at speed
  hold(plant, {-4.2, 0.0, 0.0}, 28.0, check);  // brake to a stop
  hold(plant, {0.0, 0.3, 0.0}, 30.0, check);   // steer at standstill
  EXPECT_GT(max_speed, 14.0);
  EXPECT_NEAR(plant.state().vx, 0.0, 1e-2);
}

TEST(KartPlant, SteeringColumnFollowsItsLagAndRateLimit) {
  const SimConfig config;
  KartPlant plant(KartParams{}, config, {{0.0, 0.0, 0.0}, 3.0});
  double previous = 0.0;
  double fastest = 0.0;
  hold(plant, {0.0, 0.4, 0.0}, 1.0, [&](const PlantState& s) {
    fastest = std::max(fastest, (s.column_angle_rad - previous) / plant.stepSeconds());
    previous = s.column_angle_rad;
  });
  EXPECT_LE(fastest, config.actuators.steering_rate_max_rad_per_s * (1.0 + 1e-9));
  EXPECT_NEAR(plant.state().column_angle_rad, 0.4, 1e-3);
  EXPECT_NEAR(plant.state().wheel_angle_rad, 0.94 * 0.4 - 0.63 * 0.4 * 0.4 * 0.4, 1e-3);
}

}  // namespace
}  // namespace kart::sim
