// Sim config: defaults that simulate, a mismatch that is small but real, clear errors.

#include "sim/sim_config.h"

#include <gtest/gtest.h>

#include "common/config.h"
#include "tests/test_util/input_error_assertions.h"

namespace kart::sim {
namespace {

TEST(SimConfig, DefaultsAreValidAndRoundTripThroughYaml) {
  const SimConfig defaults;
  EXPECT_NO_THROW(validateSimConfig(defaults, "defaults"));
  SimConfig read;
  read.physics_rate_hz = 1.0;
  readConfigText(configToYaml(defaults), "round trip", read);
  EXPECT_EQ(configToYaml(read), configToYaml(defaults));
}

TEST(SimConfig, DefaultMismatchIsSmallButReal) {
  const KartParams nominal;
  const KartParams plant = plantParams(nominal, MismatchConfig{});
  const double front = plant.tyre_front.d / nominal.tyre_front.d;
  const double rear = plant.tyre_rear.d / nominal.tyre_rear.d;
  const double stiffness = plant.tyre_front.b / nominal.tyre_front.b;
  for (const double ratio : {front, rear, stiffness}) {
    EXPECT_NE(ratio, 1.0);
    EXPECT_NEAR(ratio, 1.0, 0.1);
  }
  EXPECT_NE(plant.tyre_rear.e, nominal.tyre_rear.e);
  // Everything the mismatch does not name is the nominal kart's.
  EXPECT_EQ(plant.chassis.cog_to_front_m, nominal.chassis.cog_to_front_m);
  EXPECT_EQ(plant.steering.map_cubic, nominal.steering.map_cubic);
  const KartParams same = plantParams(nominal, MismatchConfig{1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0});
  EXPECT_EQ(same.tyre_front.d, nominal.tyre_front.d);
  EXPECT_EQ(same.chassis.yaw_inertia_kgm2, nominal.chassis.yaw_inertia_kgm2);
}

TEST(SimConfig, ShiftedCentreOfMassMovesTheAxlesNotTheBody) {
  const KartParams nominal;
  MismatchConfig mismatch;
  mismatch.cog_forward_shift_m = -0.05;  // 5 cm back
  const KartParams plant = plantParams(nominal, mismatch);
  EXPECT_NEAR(plant.chassis.cog_to_front_m, nominal.chassis.cog_to_front_m + 0.05, 1e-15);
  EXPECT_NEAR(plant.chassis.cog_to_rear_m, nominal.chassis.cog_to_rear_m - 0.05, 1e-15);
  EXPECT_NEAR(plant.wheelbase(), nominal.wheelbase(), 1e-15);
  EXPECT_NEAR(plant.chassis.footprint_front_m, nominal.chassis.footprint_front_m + 0.05, 1e-15);
  EXPECT_NEAR(plant.chassis.footprint_rear_m, nominal.chassis.footprint_rear_m - 0.05, 1e-15);
  SimConfig config;
  config.mismatch.cog_forward_shift_m = 0.5;
  test::expectInputError(
      [&] { validateSimConfig(config, "sim.yaml"); },
      {"sim.yaml", 0, "mismatch.cog_forward_shift_m", "must be in [-0.39, 0.39], not 0.5"});
}

TEST(SimConfig, RejectsRatesThatDoNotDivideThePhysicsRate) {
  SimConfig config;
  config.sensors.imu.rate_hz = 300.0;
  test::expectInputError([&] { validateSimConfig(config, "sim.yaml"); },
                         {"sim.yaml", 0, "sensors.imu.rate_hz", "divide"});
  config = SimConfig{};
  config.log_rate_hz = 3000.0;
  test::expectInputError([&] { validateSimConfig(config, "sim.yaml"); },
                         {"sim.yaml", 0, "log_rate_hz", "divide"});
}

TEST(SimConfig, RejectsImpossibleValuesByName) {
  SimConfig config;
  config.suspension.stiffness_rear_n_per_m = -1.0;
  test::expectInputError(
      [&] { validateSimConfig(config, "sim.yaml"); },
      {"sim.yaml", 0, "suspension.stiffness_rear_n_per_m", "must be in (0, 10000000], not -1"});
  config = SimConfig{};
  config.tyre.relaxation_lateral_m = 0.0;
  test::expectInputError([&] { validateSimConfig(config, "sim.yaml"); },
                         {"sim.yaml", 0, "tyre.relaxation_lateral_m", "must be in (0, 10], not 0"});
}

TEST(SimConfig, UnknownKeysAreRefusedWithTheirLine) {
  SimConfig config;
  test::expectInputError(
      [&] { readConfigText("sensors:\n  imu:\n    rate: 100\n", "sim.yaml", config); },
      {"sim.yaml", 3, "sensors.imu.rate", "unknown"});
}

}  // namespace
}  // namespace kart::sim
