// Spatial dynamics: the Jacobians against finite differences (and the structured product
// against them), and the kinematics by hand.

#include "models/spatial_dynamics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "common/finite_difference.h"
#include "models/nominal_model.h"
#include "tests/test_util/numeric_assertions.h"
#include "tests/tracks/track_fixtures.h"

namespace kart {
namespace {

StateVector state(double vx, double vy, double r, double e_psi, double e_y, double acc,
                  double steer, double tv, double t) {
  StateVector x;
  x << vx, vy, r, e_psi, e_y, acc, steer, tv, t;
  return x;
}

TEST(SpatialDynamics, JacobiansMatchFiniteDifferences) {
  const Track track("circle", test::circlePoints(15.0, 300, 3.0, 3.0));
  const NominalModel model{KartParams{}};
  const SpatialDynamics dynamics(model, track);
  InputVector u;
  u << 0.7, -0.3, 0.2, 0.1;
  std::srand(3);
  const SpatialDynamics::Sensitivity sensitivity = SpatialDynamics::Sensitivity::Random();
  for (const StateVector& x : {state(6.0, 0.2, 0.5, 0.1, 0.8, 1.0, 0.1, 0.3, 2.0),
                               state(11.0, -0.4, -0.6, -0.3, -1.5, -2.0, -0.2, -1.0, 0.5)}) {
    StateJacobian dx;
    InputJacobian du;
    const double s = 10.0;
    const StateVector value = dynamics.derivative(s, x, u, &dx, &du);
    EXPECT_TRUE(test::compareMatrices(value, dynamics.derivative(s, x, u), 1e-14));
    const Eigen::MatrixXd numeric_x = centralDifferenceJacobian(
        [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
          return dynamics.derivative(s, StateVector(z), u);
        },
        Eigen::VectorXd(x));
    const Eigen::MatrixXd numeric_u = centralDifferenceJacobian(
        [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
          return dynamics.derivative(s, x, InputVector(z));
        },
        Eigen::VectorXd(u));
    EXPECT_TRUE(test::compareMatrices(dx, numeric_x, test::kFiniteDifferenceTolerance));
    EXPECT_TRUE(test::compareMatrices(du, numeric_u, test::kFiniteDifferenceTolerance));
    // The structured product (the RK4 sensitivities' kernel) is these Jacobians times any
    // sensitivities Z = z': k' = f_x Z + [0, f_u].
    SpatialDynamics::Sensitivity k;
    EXPECT_TRUE(
        test::compareMatrices(dynamics.derivativeAlong(s, x, u, sensitivity, k), value, 1e-14));
    Eigen::Matrix<double, kStateSize, kStateSize + kInputSize> dense = dx * sensitivity.transpose();
    dense.rightCols<kInputSize>() += du;
    EXPECT_TRUE(test::compareMatrices(k.transpose(), dense, 1e-12));
  }
}

TEST(SpatialDynamics, OnTheCentreLineTimeGrowsAsOneOverSpeed) {
  const Track track("circle", test::circlePoints(20.0, 300, 3.0, 3.0));
  const NominalModel model{KartParams{}};
  const SpatialDynamics dynamics(model, track);
  // Following the circle at 5 m/s with r = v / R: heading error and offset stay constant.
  const double v = 5.0, radius = track.length() / (2.0 * M_PI);
  const StateVector x = state(v, 0.0, v / radius, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  const StateVector d = dynamics.derivative(3.0, x, InputVector::Zero());
  EXPECT_NEAR(d(kTime), 1.0 / v, 1e-12);
  EXPECT_NEAR(d(kEpsi), 0.0, 1e-3 / radius);  // spline curvature ~ 1/R
  EXPECT_NEAR(d(kEy), 0.0, 1e-12);
  EXPECT_NEAR(d(kVx), 0.0, 1e-12);
}

TEST(SpatialDynamics, OffsetToTheInsideOfATurnTravelsFaster) {
  const Track track("circle", test::circlePoints(20.0, 300, 3.0, 3.0));
  const NominalModel model{KartParams{}};
  const SpatialDynamics dynamics(model, track);
  const StateVector centre = state(5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  StateVector inside = centre;
  inside(kEy) = 2.0;  // left of a counter-clockwise circle: the inside
  EXPECT_NEAR(dynamics.progressRate(1.0, inside) / dynamics.progressRate(1.0, centre),
              1.0 / (1.0 - 2.0 / 20.0), 1e-3);
}

}  // namespace
}  // namespace kart
