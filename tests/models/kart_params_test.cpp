#include "models/kart_params.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/config.h"
#include "common/input_error.h"
#include "tests/test_util/input_error_assertions.h"
#include "tests/test_util/temporary_path.h"

namespace kart {
namespace {

const std::string kShipped = std::string(KART_SOURCE_DIR) + "/models/kart.yaml";

TEST(KartParams, ShippedFileHoldsThePublishedDefaults) {
  const KartParams loaded = loadKartParams(kShipped);
  EXPECT_EQ(configToYaml(loaded), configToYaml(KartParams{}));
  EXPECT_DOUBLE_EQ(loaded.wheelbase(), 1.19);
  EXPECT_EQ(loaded.tyre_rear.b, 5.2);
}

std::string writeTemporary(const std::string& name, const std::string& text) {
  const std::string path = test::temporaryPath(name);
  std::ofstream(path) << text;
  return path;
}

// Expects the file to be refused naming `field` (at `line`: 0 for checks of the values,
// which are not tied to one line).
void expectRefused(const std::string& text, int line, const std::string& field,
                   const std::string& words) {
  const std::string path = writeTemporary("kart_params_test.yaml", text);
  test::expectInputError([&] { loadKartParams(path); }, {path, line, field, words});
  std::filesystem::remove(path);
}

TEST(KartParams, RefusesUnknownKeysAndImpossibleValues) {
  expectRefused("chassis:\n  mass: 190\n", 2, "chassis.mass", "unknown key");
  expectRefused("chassis:\n  mass_kg: -1\n", 2, "chassis.mass_kg", "must be in [10, 2000], not -1");
  expectRefused("tyre_rear: {b: 0}\n", 1, "tyre_rear.b", "must be in (0, 100], not 0");
  expectRefused("steering: {map_cubic: -2.0}\n", 0, "steering.map_cubic", "must rise");
  expectRefused("drive: {max_acceleration_coefficients: [1, 2]}\n", 0,
                "drive.max_acceleration_coefficients", "expected 4");
}

TEST(KartParams, SteeringMapAtFullLockStaysUnderTheWheelCap) {
  const KartParams p;
  // 0.94 * 0.5 - 0.63 * 0.125 = 0.39125 rad = 22.4 deg < 25 deg.
  EXPECT_NEAR(wheelAngleOfColumn(p.steering, p.steering.column_max_rad), 0.39125, 1e-12);
  EXPECT_LT(wheelAngleOfColumn(p.steering, p.steering.column_max_rad), p.steering.wheel_max_rad);
  EXPECT_NEAR(wheelAngleOfColumn(p.steering, -0.2), -(0.94 * 0.2 - 0.63 * 0.008), 1e-12);
}

TEST(KartParams, MaxForwardAccelerationIsTheFitBoundedByPower) {
  const KartParams p;
  EXPECT_NEAR(maxForwardAcceleration(p, 0.0), 1.917, 1e-12);
  EXPECT_NEAR(maxForwardAcceleration(p, -3.0), 1.917, 1e-12);
  // At 5 m/s the fit: 1.917 - 0.057 - 0.3775 + 0.29875 = 1.78125 (power allows 6.0).
  EXPECT_NEAR(maxForwardAcceleration(p, 5.0), 1.78125, 1e-12);
  // At 20 m/s the fit gives 14.8, the motors 2 * 2800 / (186 * 20) = 1.505.
  EXPECT_NEAR(maxForwardAcceleration(p, 20.0), 5600.0 / (186.0 * 20.0), 1e-12);
}

}  // namespace
}  // namespace kart
