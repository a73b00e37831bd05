// The race runner's pieces that can be checked by hand: the footprint's track violation, the
// informed controller, the latency charged to the plant, the shipped race config, the
// learning LbNMPC's speed cap on another track.

#include "experiments/race.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "common/config.h"
#include "controller/gp_interval_models.h"
#include "models/gp_model_file.h"
#include "tests/test_util/input_error_assertions.h"
#include "tests/tracks/track_fixtures.h"

namespace kart::experiments {
namespace {

TEST(FootprintViolation, IsZeroInsideAndTheCornersExcessOutside) {
  // The stadium's bottom straight runs along y = -12 (heading +x), 2.5 m to either edge.
  const Track track("stadium", test::stadiumPoints(120.0, 12.0, 0.5));
  const KartParams params;
  const double half_width = params.chassis.half_width_m;
  EXPECT_EQ(footprintViolation(track, params, {50.0, -12.0, 0.0}, 50.0), 0.0);
  // Shifted left until the left side sits 0.3 m past the left edge (y = -9.5).
  const double y = -9.5 + 0.3 - half_width;
  EXPECT_NEAR(footprintViolation(track, params, {50.0, y, 0.0}, 50.0), 0.3, 1e-6);
  // Turned by 0.2 rad on the centre line: the front-left corner swings out by
  // front sin(0.2) + half_width cos(0.2), still inside 2.5 m.
  const double reach =
      params.chassis.footprint_front_m * std::sin(0.2) + half_width * std::cos(0.2);
  ASSERT_LT(reach, 2.5);
  EXPECT_EQ(footprintViolation(track, params, {50.0, -12.0, 0.2}, 50.0), 0.0);
  EXPECT_NEAR(footprintViolation(track, params, {50.0, -12.0 + 2.5 - reach + 0.1, 0.2}, 50.0), 0.1,
              1e-6);
}

/// The race logs' driven states and commands as one comparable table.
std::vector<std::vector<double>> drivenRows(const RaceOutcome& outcome) {
  std::vector<std::vector<double>> rows;
  for (const RaceLogRow& r : outcome.log) {
    rows.push_back({r.time, r.measured.x, r.measured.y, r.measured.vx, r.command.acc,
                    r.command.steer, r.command.tv});
  }
  return rows;
}

TEST(InformedController, IsTheNominalOneWhenThePlantHasNoMismatch) {
  const Track track = loadTrack(std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv");
  const KartParams params;
  RaceConfig config;
  config.max_seconds_per_lap = 8.0;  // the first straight and corner are enough
  config.sim.mismatch = sim::MismatchConfig{1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0};  // neutral
  const RaceOutcome nominal = runRace(track, params, config, 1, "");
  config.controller = ControllerKind::kInformed;
  const RaceOutcome informed = runRace(track, params, config, 1, "");
  ASSERT_GT(nominal.log.size(), 100u);
  EXPECT_EQ(drivenRows(informed), drivenRows(nominal));

  // With the plant's grip lowered, the informed model believes in less grip and drives
  // otherwise, while the nominal one (which does not know) drives as before.
  config.sim.mismatch.tyre_front_peak_scale = config.sim.mismatch.tyre_rear_peak_scale = 0.85;
  const RaceOutcome told = runRace(track, params, config, 1, "");
  config.controller = ControllerKind::kNominal;
  const RaceOutcome untold = runRace(track, params, config, 1, "");
  EXPECT_NE(drivenRows(told), drivenRows(untold));
  double fastest_told = 0.0, fastest_untold = 0.0;
  for (const RaceLogRow& r : told.log) fastest_told = std::max(fastest_told, r.measured.vx);
  for (const RaceLogRow& r : untold.log) fastest_untold = std::max(fastest_untold, r.measured.vx);
  EXPECT_LT(fastest_told, fastest_untold);  // it brakes earlier for the first corner
}

/// The command in force in the sim log at time t (its row at or after t).
Command commandInForceAt(const std::vector<sim::SimLogRow>& log, double t) {
  for (const sim::SimLogRow& row : log) {
    if (row.truth.time >= t - 1e-9) return row.command;
  }
  return log.back().command;
}

TEST(Latency, AFixedLatencyDelaysEachCommandAndALongOneSkipsTicks) {
  const Track track = loadTrack(std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv");
  const KartParams params;
  RaceConfig config;
  config.max_seconds_per_lap = 3.0;
  const RaceOutcome zero = runRace(track, params, config, 1, "");
  config.latency.mode = LatencyMode::kFixed;
  config.latency.seconds = 0.0;
  EXPECT_EQ(drivenRows(runRace(track, params, config, 1, "")), drivenRows(zero));

  // 20 ms: each command is in force from 20 ms after its tick, the one before until then
  // (with none, from the tick on).
  config.latency.seconds = 0.02;
  const RaceOutcome late = runRace(track, params, config, 1, "");
  ASSERT_GT(late.log.size(), 40u);
  EXPECT_EQ(late.skipped_ticks, 0);
  int checked = 0;
  for (std::size_t i = 1; i + 1 < late.log.size(); ++i) {
    const RaceLogRow& row = late.log[i];
    EXPECT_NEAR(row.time, 0.05 * static_cast<double>(i), 1e-9);
    EXPECT_DOUBLE_EQ(row.latency_ms, 20.0);
    if (row.command.steer == late.log[i - 1].command.steer) continue;
    // The sim log's row at a time holds the command of the physics steps up to it.
    EXPECT_EQ(commandInForceAt(late.sim_log, row.time + 0.02).steer, late.log[i - 1].command.steer);
    EXPECT_EQ(commandInForceAt(late.sim_log, row.time + 0.03).steer, row.command.steer);
    ++checked;
  }
  EXPECT_GT(checked, 20);

  // 120 ms, past two periods: a tick every third period, two skipped each.
  config.latency.seconds = 0.12;
  const RaceOutcome slow = runRace(track, params, config, 1, "");
  ASSERT_GT(slow.log.size(), 10u);
  for (std::size_t i = 1; i < slow.log.size(); ++i) {
    EXPECT_NEAR(slow.log[i].time - slow.log[i - 1].time, 0.15, 1e-9);
  }
  EXPECT_EQ(slow.log.front().skipped_ticks, 2);
  EXPECT_GE(slow.skipped_ticks, 2 * static_cast<int>(slow.log.size() - 1));
}

TEST(RaceConfig, RejectsANegativeLatencyAndANonPositiveCpuScale) {
  RaceConfig config;
  config.latency.seconds = -0.01;
  test::expectInputError([&] { validateRaceConfig(config, "race.yaml"); },
                         {"race.yaml", 0, "latency.seconds", "must be in [0, 10], not -0.01"});
  config.latency.seconds = 0.0;
  config.latency.cpu_scale = 0.0;
  test::expectInputError([&] { validateRaceConfig(config, "race.yaml"); },
                         {"race.yaml", 0, "latency.cpu_scale", "must be in (0, 1000], not 0"});
}

TEST(RaceConfig, UnderMeasuredLatencyIpoptStopsWithinTheDeadline) {
  RaceConfig config;
  config.ipopt.max_seconds = 5.0;
  EXPECT_EQ(raceControllerSettings(config).ipopt.max_seconds, 5.0);  // zero: physics waits
  config.latency.mode = LatencyMode::kMeasured;
  EXPECT_DOUBLE_EQ(raceControllerSettings(config).ipopt.max_seconds, 0.1);  // 2 x 50 ms
  config.latency.cpu_scale = 10.0;  // a computer 10 times slower: a tenth of the wall time
  EXPECT_DOUBLE_EQ(raceControllerSettings(config).ipopt.max_seconds, 0.01);
  config.latency.deadline_periods = 0.0;
  EXPECT_EQ(raceControllerSettings(config).ipopt.max_seconds, 5.0);
  config.latency.deadline_periods = -1.0;
  test::expectInputError(
      [&] { validateRaceConfig(config, "race.yaml"); },
      {"race.yaml", 0, "latency.deadline_periods", "must be in [0, 100], not -1"});
  config.latency.mode = LatencyMode::kFixed;  // a fixed latency charges no compute time
  config.latency.deadline_periods = 2.0;
  EXPECT_EQ(raceControllerSettings(config).ipopt.max_seconds, 5.0);
}

TEST(RaceConfig, RejectsAControlPeriodOffThePhysicsSteps) {
  RaceConfig config;
  config.nmpc.control_period_s = 0.0505;
  test::expectInputError([&] { validateRaceConfig(config, "race.yaml"); },
                         {"race.yaml", 0, "nmpc.control_period_s", "physics steps"});
  config.nmpc.control_period_s = 0.05;
  EXPECT_NO_THROW(validateRaceConfig(config, "race.yaml"));
}

TEST(RaceConfig, ThePlantSwitchStudyLoadsWithItsPlantChangeAndCost) {
  // The main job races it; a key renamed in the code must not leave it behind.
  const std::string path = std::string(KART_SOURCE_DIR) + "/experiments/configs/plant_switch.yaml";
  RaceConfig config;
  loadConfigFile(path, config);
  EXPECT_NO_THROW(validateRaceConfig(config, path));
  ASSERT_EQ(config.sim.mismatch_schedule.size(), 1u);
  const sim::MismatchPhase& phase = config.sim.mismatch_schedule.front();
  EXPECT_EQ(phase.from_s, 31.0);  // after lap 1 (30.6-30.8 s)
  EXPECT_EQ(phase.ramp_s, 0.0);
  const sim::MismatchConfig before;  // the default plant's, until the switch
  EXPECT_LT(phase.mismatch.tyre_front_peak_scale, before.tyre_front_peak_scale);
  EXPECT_LT(phase.mismatch.tyre_rear_peak_scale, before.tyre_rear_peak_scale);
  EXPECT_EQ(config.sim.mismatch.tyre_front_peak_scale, before.tyre_front_peak_scale);
  EXPECT_GT(config.ocp.weights.rear_grip, 0.0);
  EXPECT_GT(config.ocp.weights.d_steer, OcpWeights{}.d_steer);  // above the paper's
}

TEST(AdaptiveLbNmpc, OnALongerStraightThanItsDataItDrivesFasterAsItLearns) {
  // technical.csv's straight is longer than any of indoor180, where the shipped model's data
  // were driven. The fixed LbNMPC never plans past the data's fastest vx (the cap); the
  // learning one goes past it once it has driven near it, and its laps get faster.
  const Track track = loadTrack(std::string(KART_SOURCE_DIR) + "/tracks/technical.csv");
  const KartParams params;
  RaceConfig config;
  config.controller = ControllerKind::kGp;
  config.gp_model = std::string(KART_SOURCE_DIR) + "/models/gp/indoor180.json";
  config.gp.online.enabled = true;
  const double data = fastestDataSpeed(loadGpModel(config.gp_model));
  const RaceOutcome outcome = runRace(track, params, config, 4, "");
  ASSERT_EQ(outcome.lap_times_s.size(), 4u);
  EXPECT_EQ(outcome.max_track_violation_m, 0.0);
  EXPECT_LT(outcome.lap_times_s[3], outcome.lap_times_s[1] - 0.2);  // the first flying lap's
  double fastest[4] = {0.0, 0.0, 0.0, 0.0};
  for (const RaceLogRow& r : outcome.log) {
    const auto lap =
        std::min<std::size_t>(3, static_cast<std::size_t>(r.progress_m / track.length()));
    fastest[lap] = std::max(fastest[lap], r.measured.vx);
  }
  EXPECT_LT(fastest[0], data);         // lap 1, from a standing start: within the data
  EXPECT_GT(fastest[2], data + 0.25);  // lap 3: past it, where it has learnt
  EXPECT_GT(fastest[3], fastest[2]);   // and further on
}

}  // namespace
}  // namespace kart::experiments
