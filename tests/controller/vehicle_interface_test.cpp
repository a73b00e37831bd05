#include "controller/vehicle_interface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace kart {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(CommandLimits, ComeFromTheKartParameters) {
  KartParams params;
  params.drive.max_braking_mps2 = 3.0;
  params.steering.column_max_rad = 0.4;
  const CommandLimits limits = commandLimitsOf(params);
  EXPECT_EQ(limits.acc_min, -3.0);
  EXPECT_EQ(limits.acc_max, 2.0);
  EXPECT_EQ(limits.steer_max, 0.4);
  EXPECT_EQ(limits.tv_max, 1.7);
}

TEST(SafeCommand, AcceptsCommandsInRange) {
  CommandCheck check;
  const Command sent = safeCommand({1.0, -0.2, 0.5}, {}, CommandLimits{}, &check);
  EXPECT_EQ(check, CommandCheck::kAccepted);
  EXPECT_EQ(sent.acc, 1.0);
  EXPECT_EQ(sent.steer, -0.2);
  EXPECT_EQ(sent.tv, 0.5);
}

TEST(SafeCommand, ClampsEachFieldToItsLimit) {
  const CommandLimits limits;
  CommandCheck check;
  const Command sent = safeCommand({9.0, -3.0, 2.5}, {}, limits, &check);
  EXPECT_EQ(check, CommandCheck::kClamped);
  EXPECT_EQ(sent.acc, limits.acc_max);
  EXPECT_EQ(sent.steer, -limits.steer_max);
  EXPECT_EQ(sent.tv, limits.tv_max);
  EXPECT_EQ(safeCommand({-10.0, 0.0, 0.0}, {}, limits).acc, limits.acc_min);
}

TEST(SafeCommand, RejectsNonFiniteAndHoldsThePreviousCommand) {
  const Command previous{0.3, 0.1, -0.2};
  for (const Command& bad : {Command{kNaN, 0, 0}, Command{0, kInf, 0}, Command{0, 0, -kInf}}) {
    CommandCheck check;
    const Command sent = safeCommand(bad, previous, CommandLimits{}, &check);
    EXPECT_EQ(check, CommandCheck::kRejected);
    EXPECT_EQ(sent.acc, previous.acc);
    EXPECT_EQ(sent.steer, previous.steer);
    EXPECT_EQ(sent.tv, previous.tv);
  }
}

TEST(Observation, FiniteCheckCoversEveryField) {
  EXPECT_TRUE(isFinite(Observation{}));
  for (int field = 0; field < 9; ++field) {
    Observation o;
    double* fields[] = {&o.time, &o.x, &o.y, &o.yaw, &o.vx, &o.vy, &o.yaw_rate, &o.ax, &o.ay};
    *fields[field] = kNaN;
    EXPECT_FALSE(isFinite(o)) << "field " << field;
  }
}

}  // namespace
}  // namespace kart
