// The nominal model: its Jacobian against finite differences, and its forces against
// physics worked out by hand.

#include "models/nominal_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "common/finite_difference.h"
#include "tests/test_util/numeric_assertions.h"

namespace kart {
namespace {

constexpr double kG = 9.81;

AccelerationInput input(double vx, double vy, double r, double acc, double steer, double tv) {
  AccelerationInput x;
  x << vx, vy, r, acc, steer, tv;
  return x;
}

TEST(NominalModel, JacobianMatchesFiniteDifferences) {
  const NominalModel model{KartParams{}};
  for (const AccelerationInput& x :
       {input(6.0, 0.2, 0.5, 1.0, 0.1, 0.3), input(10.0, -0.5, -0.9, -2.0, -0.2, -1.0),
        input(3.0, 0.8, 1.4, 1.9, 0.45, 1.6), input(14.0, 0.0, 0.1, -4.0, 0.02, 0.0)}) {
    AccelerationJacobian jacobian;
    const AccelerationOutput value = model.evaluate(x, &jacobian);
    EXPECT_TRUE(test::compareMatrices(value, model.evaluate(x), 1e-14));
    const Eigen::MatrixXd numeric = centralDifferenceJacobian(
        [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
          return model.evaluate(AccelerationInput(z));
        },
        Eigen::VectorXd(x));
    EXPECT_TRUE(test::compareMatrices(jacobian, numeric, test::kFiniteDifferenceTolerance))
        << "at " << x.transpose();
  }
}

TEST(NominalModel, StraightAheadWithoutTorqueVectoringHasNoLateralOrYawAcceleration) {
  const NominalModel model{KartParams{}};
  const AccelerationOutput a = model.evaluate(input(8.0, 0.0, 0.0, 1.5, 0.0, 0.0));
  EXPECT_NEAR(a(0), 0.0, 1e-12);
  EXPECT_NEAR(a(1), 0.0, 1e-12);
}

TEST(NominalModel, TorqueVectoringYawMomentIsHalfTrackTimesHalfMassTimesTv) {
  const KartParams params;
  const NominalModel model{params};
  const double tv = 1.2;
  const AccelerationOutput a = model.evaluate(input(8.0, 0.0, 0.0, 0.0, 0.0, tv));
  // Straight ahead, no slip: only M = w_r m tv / 2 acts (the ellipse only scales F_y = 0).
  EXPECT_NEAR(a(1),
              params.chassis.half_track_rear_m * 0.5 * params.chassis.mass_kg * tv /
                  params.chassis.yaw_inertia_kgm2,
              1e-12);
  EXPECT_NEAR(a(0), 0.0, 1e-12);
}

TEST(NominalModel, SmallSteeringGivesTheLinearFrontForce) {
  const KartParams params;
  const NominalModel model{params};
  const double beta = 1e-4, vx = 5.0;
  const AccelerationOutput a = model.evaluate(input(vx, 0.0, 0.0, 0.0, beta, 0.0));
  // F_yf = (m g l_r / L / g) B C D delta; only the front wheel slips.
  const double delta = params.steering.map_linear * beta;
  const double front_mass =
      params.chassis.mass_kg * params.chassis.cog_to_rear_m / params.wheelbase();
  const double force =
      front_mass * params.tyre_front.b * params.tyre_front.c * params.tyre_front.d * delta;
  EXPECT_NEAR(a(0), force / params.chassis.mass_kg, 1e-6 * std::abs(a(0)));
  EXPECT_NEAR(a(1), params.chassis.cog_to_front_m * force / params.chassis.yaw_inertia_kgm2,
              1e-6 * std::abs(a(1)));
}

TEST(NominalModel, SteadySideslipBalancesAtTheGripOfEachAxle) {
  // Pure sideslip (vy only, no steering, no yaw): each axle pushes back with its own grip,
  // the front with D_f per unit of its carried mass at large slip.
  const KartParams params;
  const NominalModel model{params};
  const double vx = 1.0, vy = -50.0;  // alpha ~ +89 deg at every wheel
  const AccelerationOutput a = model.evaluate(input(vx, vy, 0.0, 0.0, 0.0, 0.0));
  const double lf = params.chassis.cog_to_front_m, lr = params.chassis.cog_to_rear_m;
  const double wheelbase = lf + lr;
  auto mf = [](const PacejkaParams& p, double alpha) {
    return p.d * std::sin(p.c * std::atan(p.b * alpha));
  };
  const double alpha = std::atan(50.0);
  const double expected = (lr / wheelbase) * mf(params.tyre_front, alpha) +
                          (lf / wheelbase) * mf(params.tyre_rear, alpha);
  EXPECT_NEAR(a(0), expected, 1e-9);
  EXPECT_LT(a(0), std::max(params.tyre_front.d, params.tyre_rear.d) + 1e-9);
  EXPECT_GT(a(0), 0.0);
}

TEST(NominalModel, DrivingHardLeavesTheRearLessSideForce) {
  const KartParams params;
  const NominalModel model{params};
  const double lf = params.chassis.cog_to_front_m, lr = params.chassis.cog_to_rear_m;
  const double m = params.chassis.mass_kg, h = params.chassis.cog_height_m;
  const double vx = 6.0, r = 0.4, vy = -lf * r;  // the front wheel does not slip
  auto rear_force = [&](double acc) {
    const AccelerationOutput a = model.evaluate(input(vx, vy, r, acc, 0.0, 0.0));
    return m * (a(0) + vx * r);  // only the rear wheels push sideways
  };
  // By hand, per rear wheel: the load grows by (g l_f + h a) / (g l_f), and the friction
  // ellipse leaves sqrt(1 - (F_x / (mu F_z))^2) of the side force, F_x = m a / 2.
  const double acc = 2.0;
  const double load = 0.5 * m * (kG * lf + h * acc) / (lf + lr);
  const double ratio = 0.5 * m * acc / (params.tyre_rear.d / kG * load);
  const double expected = (kG * lf + h * acc) / (kG * lf) * std::sqrt(1.0 - ratio * ratio);
  EXPECT_LT(expected, 1.0);
  EXPECT_NEAR(rear_force(acc) / rear_force(0.0), expected, 1e-3);  // the wheels' w_r r differ
  EXPECT_GT(rear_force(0.0), 0.0);
}

TEST(NominalModel, ARearGripShareScalesTheRearForcesAndTheirRoomForDrive) {
  const KartParams params;
  const NominalModel full{params};
  NominalModel worn{params};
  EXPECT_EQ(worn.rearGripShare(), 1.0);
  const double share = 0.8;
  worn.setRearGripShare(share);
  const double lf = params.chassis.cog_to_front_m, lr = params.chassis.cog_to_rear_m;
  const double m = params.chassis.mass_kg, iz = params.chassis.yaw_inertia_kgm2;
  const double vx = 6.0, r = 0.4, vy = -lf * r;  // the front wheel does not slip
  // Coasting (no ellipse): every rear force is `share` of the full one, the front's as was.
  const AccelerationInput coast = input(vx, vy, r, 0.0, 0.0, 0.0);
  const double rear = full.rearLateralAcceleration(coast);
  EXPECT_GT(rear, 0.5);
  EXPECT_NEAR(worn.rearLateralAcceleration(coast), share * rear, 1e-12);
  const AccelerationOutput change = worn.evaluate(coast) - full.evaluate(coast);
  EXPECT_NEAR(change(0), (share - 1.0) * rear, 1e-12);
  EXPECT_NEAR(change(1), -lr * m * (share - 1.0) * rear / iz, 1e-12);
  // Driving, the ellipse leaves less of the smaller peak: the force falls by more than
  // `share`, as the hand formula of DrivingHardLeavesTheRearLessSideForce on a peak share D.
  const double acc = 2.0;
  const AccelerationInput drive = input(vx, vy, r, acc, 0.0, 0.0);
  const double load = 0.5 * m * (kG * lf + acc * params.chassis.cog_height_m) / (lf + lr);
  const auto ellipse = [&](double peak) {
    const double ratio = 0.5 * m * acc / (peak / kG * load);
    return std::sqrt(1.0 - ratio * ratio);
  };
  const double d = params.tyre_rear.d;
  EXPECT_NEAR(worn.rearLateralAcceleration(drive) / full.rearLateralAcceleration(drive),
              share * ellipse(share * d) / ellipse(d), 1e-3);  // the wheels' w_r r differ
  // Its Jacobian is the model's.
  const AccelerationInput x = input(7.0, 0.3, 0.6, 1.2, 0.12, 0.4);
  AccelerationJacobian jacobian;
  static_cast<void>(worn.evaluate(x, &jacobian));
  const Eigen::MatrixXd numeric = centralDifferenceJacobian(
      [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
        return worn.evaluate(AccelerationInput(z));
      },
      Eigen::VectorXd(x));
  EXPECT_TRUE(test::compareMatrices(jacobian, numeric, test::kFiniteDifferenceTolerance));
  EXPECT_THROW(worn.setRearGripShare(0.0), std::invalid_argument);
  EXPECT_THROW(worn.setRearGripShare(1.1), std::invalid_argument);
  EXPECT_THROW(worn.setRearGripShare(std::nan("")), std::invalid_argument);
  worn.setRearGripShare(1.0);
  EXPECT_EQ(worn.evaluate(drive), full.evaluate(drive));
}

}  // namespace
}  // namespace kart
