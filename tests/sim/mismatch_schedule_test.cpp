// A plant that changes during a run: the schedule's phase and blend at any time, the
// vehicle switching its plant at the stated time (the tyres' grip shows in the lateral
// acceleration a steady turn can hold), and bad schedules refused by field.

#include <gtest/gtest.h>

#include "common/config.h"
#include "common/input_error.h"
#include "sim/sim_config.h"
#include "sim/sim_vehicle.h"

namespace kart::sim {
namespace {

SimConfig scheduled() {
  SimConfig c;
  MismatchPhase later;
  later.from_s = 2.0;
  later.ramp_s = 1.0;
  later.mismatch.tyre_front_peak_scale = 0.5;
  c.mismatch_schedule.push_back(later);
  return c;
}

TEST(MismatchSchedule, PhasesAndRampsAtAnyTime) {
  const SimConfig c = scheduled();
  EXPECT_EQ(mismatchPhaseAt(c, 1.99), 0);
  EXPECT_EQ(mismatchPhaseAt(c, 2.0), 1);
  EXPECT_DOUBLE_EQ(mismatchAt(c, 1.0).tyre_front_peak_scale, c.mismatch.tyre_front_peak_scale);
  const double before = c.mismatch.tyre_front_peak_scale;
  EXPECT_NEAR(mismatchAt(c, 2.5).tyre_front_peak_scale, 0.5 * (before + 0.5), 1e-12);
  EXPECT_DOUBLE_EQ(mismatchAt(c, 3.0).tyre_front_peak_scale, 0.5);
  // Keys a phase leaves out are the defaults', not the phase before's.
  EXPECT_DOUBLE_EQ(mismatchAt(c, 9.0).tyre_rear_peak_scale, MismatchConfig{}.tyre_rear_peak_scale);
}

TEST(MismatchSchedule, TheVehicleSwitchesItsPlantAtTheStatedTime) {
  SimConfig c = scheduled();
  c.mismatch_schedule[0].ramp_s = 0.0;
  const KartParams nominal;
  SimVehicle vehicle(nominal, c, {{0.0, 0.0, 0.0}, 8.0});
  const double front_before = vehicle.plant().params().tyre_front.d;
  vehicle.send({0.0, 0.0, 0.0});
  vehicle.waitUntil(1.99);
  EXPECT_EQ(vehicle.plantPhase(), 0);
  EXPECT_DOUBLE_EQ(vehicle.plant().params().tyre_front.d, front_before);
  vehicle.waitUntil(2.01);
  EXPECT_EQ(vehicle.plantPhase(), 1);
  EXPECT_DOUBLE_EQ(vehicle.plant().params().tyre_front.d, nominal.tyre_front.d * 0.5);
  EXPECT_EQ(vehicle.log().back().plant_phase, 1);
  // Half the front grip: in a hard turn the front tyre's force per load reaches its new
  // peak and no more, where the plant without the switch goes past it.
  SimVehicle reference(nominal, SimConfig{}, {{0.0, 0.0, 0.0}, 8.0});
  reference.send({0.0, 0.0, 0.0});
  reference.waitUntil(vehicle.time());
  const double new_peak = nominal.tyre_front.d * 0.5 / 9.81;  // D is mass-normalised
  double most[2] = {0.0, 0.0};
  for (int i = 0; i < 2; ++i) {
    SimVehicle& v = i == 0 ? vehicle : reference;
    v.send({1.0, 0.4, 0.0});
    for (int k = 0; k < 150; ++k) {
      v.waitUntil(v.time() + 0.01);
      const WheelState& front = v.truth().wheels[kFront];
      if (front.normal_load_n > 100.0) {
        most[i] = std::max(most[i], std::abs(front.force_lateral_n) / front.normal_load_n);
      }
    }
  }
  EXPECT_LT(most[0], 1.02 * new_peak);
  EXPECT_GT(most[1], 1.2 * new_peak);
  EXPECT_EQ(vehicle.status(), SimStatus::kRunning);
}

TEST(MismatchSchedule, BadSchedulesAreRefusedByField) {
  const auto refused = [](const std::string& yaml, const std::string& field) {
    SimConfig c;
    try {
      readConfigText(yaml, "sim.yaml", c);
      validateSimConfig(c, "sim.yaml");
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "accepted: " << yaml;
  };
  refused("mismatch_schedule: [{from_s: -1}]", "mismatch_schedule[0].from_s");
  refused("mismatch_schedule: [{from_s: 5, ramp_s: -2}]", "mismatch_schedule[0].ramp_s");
  refused("mismatch_schedule: [{from_s: 10, ramp_s: 5}, {from_s: 12}]",
          "mismatch_schedule[1].from_s");
  refused("mismatch_schedule: [{from_s: 10}, {from_s: 4}]", "mismatch_schedule[1].from_s");
  refused("mismatch_schedule: [{from_s: 1, grip: 2}]", "mismatch_schedule[0].grip");
  refused("mismatch_schedule: [{from_s: 1, mismatch: {mass_scale: 0}}]",
          "mismatch_schedule[0].mismatch.mass_scale");
  refused("mismatch_schedule: {from_s: 1}", "mismatch_schedule");
  // A good one reads back from its own YAML.
  SimConfig c = scheduled();
  SimConfig again;
  readConfigText(configToYaml(c), "written", again);
  ASSERT_EQ(again.mismatch_schedule.size(), 1U);
  EXPECT_DOUBLE_EQ(again.mismatch_schedule[0].ramp_s, 1.0);
  EXPECT_DOUBLE_EQ(again.mismatch_schedule[0].mismatch.tyre_front_peak_scale, 0.5);
}

}  // namespace
}  // namespace kart::sim
