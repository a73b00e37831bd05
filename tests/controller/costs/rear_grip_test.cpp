// The rear axle's friction ellipse: its excess by hand and against finite differences, the
// cost term's value, gradient and curvature, and a solve it keeps within the rear's grip.

#include "controller/costs/rear_grip.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "common/finite_difference.h"
#include "controller/ipopt_solver.h"
#include "tests/controller/controller_fixtures.h"
#include "tests/test_util/numeric_assertions.h"
#include "tests/tracks/track_fixtures.h"

namespace kart {
namespace {

using test::stadium;
using test::stateAt;
using test::worstViolation;
using Fixture = test::OcpFixture;

TEST(RearGrip, ExcessIsTheRearAxlesFrictionEllipseByHand) {
  const KartParams p;
  const RearGrip grip(p, 1.0);
  const double lf = 0.73, wheelbase = 1.19, peak = 7.3, g = 9.81, h = 0.25;
  const double eps2 = 1e-2;
  StateVector x = stateAt(10.0);
  // Steady cornering at the rear's peak: a_y = vx r = D_r, nothing to spare.
  x(kYawRate) = peak / 10.0;
  EXPECT_NEAR(grip.excess(x), std::sqrt(peak * peak + eps2) - peak, 1e-12);
  EXPECT_NEAR(grip.excess(x), 0.0, 1e-3);
  // Braking straight at 4 m/s^2: the rear's 65 % of the brakes per unit of its mass
  // (m l_f / L), against its peak less the load the braking moves forward.
  x(kYawRate) = 0.0;
  x(kAcc) = -4.0;
  const double braking = 0.65 * 4.0 * wheelbase / lf;
  const double unloaded = peak * (1.0 - h * 4.0 / (g * lf));
  EXPECT_NEAR(grip.excess(x), std::sqrt(braking * braking + eps2) - unloaded, 1e-12);
  // Both at once: the ellipse (a circle in these units) is shared.
  x(kYawRate) = 0.5;
  EXPECT_NEAR(grip.excess(x), std::hypot(braking, 5.0) - unloaded, 1e-3);
  EXPECT_GT(grip.excess(x), 0.0);  // 4 m/s^2 of braking leaves less than 5 of cornering
  // Driving at 1.5 m/s^2: the motors act on the rear alone, which the transfer loads.
  x(kAcc) = 1.5;
  const double driving = 1.5 * wheelbase / lf;
  EXPECT_NEAR(grip.excess(x),
              std::sqrt(driving * driving + 25.0 + eps2) - peak * (1.0 + h * 1.5 / (g * lf)),
              1e-12);
  // A use of 0.9 counts only 90 % of the peak as there.
  EXPECT_NEAR(RearGrip(p, 0.9).excess(x) - grip.excess(x), 0.1 * peak * (1.0 + h * 1.5 / (g * lf)),
              1e-12);
  // Tyres with 80 % of the kart's grip: 80 % of the used peak.
  EXPECT_NEAR(grip.excess(x) - grip.excess(x, 0.8), -0.2 * peak * (1.0 + h * 1.5 / (g * lf)),
              1e-12);
  EXPECT_THROW(RearGrip(p, 0.0), std::invalid_argument);
}

TEST(RearGrip, GradientMatchesFiniteDifferences) {
  const RearGrip grip(KartParams{}, 0.9);
  for (const double acc : {-3.0, -0.2, 0.7}) {
    for (const double r : {-0.6, 0.0, 0.9}) {
      const double share = r > 0.0 ? 0.8 : 1.0;
      StateVector x = stateAt(7.0);
      x(kVy) = 0.3;
      x(kAcc) = acc;
      x(kYawRate) = r;
      x(kSteer) = 0.2;
      StateVector gradient;
      grip.excess(x, share, &gradient);
      const Eigen::MatrixXd numeric = centralDifferenceJacobian(
          [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
            return Eigen::VectorXd::Constant(1, grip.excess(StateVector(y), share));
          },
          x);
      EXPECT_TRUE(
          test::compareMatrices(gradient.transpose(), numeric, test::kFiniteDifferenceTolerance))
          << "acc " << acc << ", r " << r;
    }
  }
}

TEST(Ocp, RearGripPenaltyIsInCostGradientAndCurvature) {
  OcpSettings on;
  on.weights.rear_grip = 10.0;
  const Fixture f(stadium(), on);
  const Fixture plain(stadium());
  const int n = f.ocp.intervals();
  const RearGripTerm* term = f.ocp.costTerm<RearGripTerm>();
  ASSERT_NE(term, nullptr);
  ASSERT_EQ(plain.ocp.costTerm<RearGripTerm>(), nullptr);
  const CostContext context{f.ocp, f.data, 20.0};
  // A plan that corners too hard while it brakes on some nodes.
  OcpTrajectory plan = f.ocp.coldStart(stateAt(9.0));
  for (int j = 0; j <= n; ++j) {
    plan.x[j](kYawRate) = 0.3 + 0.02 * j;
    plan.x[j](kAcc) = j % 3 == 0 ? -3.5 : 0.5;
  }
  double expected = 0.0;
  int active = 0;
  for (int j = 1; j < n; ++j) {
    const double excess = term->grip().excess(plan.x[j]);
    if (excess <= 0.0) continue;
    ++active;
    expected +=
        0.5 * f.ocp.settings().weights.rear_grip * f.ocp.intervalLength(j) * excess * excess;
  }
  ASSERT_GT(active, 5);
  ASSERT_LT(active, n - 1);  // some nodes within the grip
  EXPECT_NEAR(f.ocp.cost(f.data, 20.0, plan) - plain.ocp.cost(plain.data, 20.0, plan), expected,
              1e-12 * expected);
  std::vector<StateVector> gx(n + 1), gx_plain(n + 1);
  std::vector<InputVector> gu(n), gu_plain(n);
  f.ocp.costGradient(f.data, 20.0, plan, gx, gu);
  plain.ocp.costGradient(plain.data, 20.0, plan, gx_plain, gu_plain);
  // Node 0 is the measurement, node N the end: the penalty is on the nodes between.
  EXPECT_FALSE(f.ocp.costTermAt(*term, 0));
  EXPECT_FALSE(f.ocp.costTermAt(*term, n));
  EXPECT_TRUE(test::compareMatrices(gx[0], gx_plain[0], 0.0));
  EXPECT_TRUE(test::compareMatrices(gx[n], gx_plain[n], 0.0));
  for (int j = 1; j < n; ++j) {
    SCOPED_TRACE(j);
    StateVector jacobian;
    const double r = term->residual(context, j, plan.x[j], &jacobian);
    const Eigen::MatrixXd numeric = centralDifferenceJacobian(
        [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
          return Eigen::VectorXd::Constant(1, term->residual(context, j, StateVector(x), nullptr));
        },
        plan.x[j]);
    EXPECT_TRUE(
        test::compareMatrices(jacobian.transpose(), numeric, test::kFiniteDifferenceTolerance));
    EXPECT_TRUE(test::compareMatrices(gx[j] - gx_plain[j], r * jacobian, 1e-12));
    StateHessian curvature = StateHessian::Zero();
    term->evaluate(context, j, plan.x[j], &plan.u[j], {nullptr, nullptr, &curvature});
    EXPECT_TRUE(test::compareMatrices(curvature, jacobian * jacobian.transpose(), 1e-12));
  }
}

TEST(IpoptOcpSolver, TheRearGripPenaltyKeepsTheBrakingPlanWithinTheRearsGrip) {
  // Into the 12 m half circle at 11 m/s: cornering alone at that speed asks 10 m/s^2 of the
  // rear, so the plan brakes, and braking takes rear grip too. Without the penalty the plan
  // asks the rear for more than it has; with it, barely more than its use (it is soft).
  OcpSettings on;
  on.weights.rear_grip = 10.0;
  const Fixture with(stadium(), on);
  const Fixture without(stadium());
  const double s0 = 100.0;
  const StateVector x0 = stateAt(11.0);
  const auto worstExcess = [&](const Fixture& f) {
    const SolveResult result = IpoptOcpSolver(test::untimedIpopt()).solve(f.ocp, s0, x0, nullptr);
    EXPECT_EQ(result.status, SolveStatus::kSolved);
    EXPECT_LT(worstViolation(f, s0, x0, result.solution.primal), 1e-6);
    double worst = -1e9;
    for (int j = 1; j < f.ocp.intervals(); ++j) {
      worst = std::max(
          worst, with.ocp.costTerm<RearGripTerm>()->grip().excess(result.solution.primal.x[j]));
    }
    return worst;
  };
  EXPECT_GT(worstExcess(without), 1.0);
  EXPECT_LT(worstExcess(with), 0.05);
}

}  // namespace
}  // namespace kart
