// The race runner's pieces that can be checked by hand: the footprint's track violation.

#include "experiments/race.h"

#include <gtest/gtest.h>

#include <cmath>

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

TEST(RaceConfig, RejectsAControlPeriodOffThePhysicsSteps) {
  RaceConfig config;
  config.nmpc.control_period_s = 0.0505;
  test::expectInputError([&] { validateRaceConfig(config, "race.yaml"); },
                         {"race.yaml", 0, "nmpc.control_period_s", "physics steps"});
  config.nmpc.control_period_s = 0.05;
  EXPECT_NO_THROW(validateRaceConfig(config, "race.yaml"));
}

}  // namespace
}  // namespace kart::experiments
