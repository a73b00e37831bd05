// The OCP and its Ipopt back-end: shooting sensitivities, the grid, and solutions that
// accelerate where they may, satisfy every constraint, and warm-start faster.

#include "controller/ocp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <stdexcept>

#include "common/finite_difference.h"
#include "controller/ipopt_solver.h"
#include "controller/rk4.h"
#include "controller/rti_solver.h"
#include "models/nominal_model.h"
#include "tests/controller/controller_fixtures.h"
#include "tests/test_util/numeric_assertions.h"
#include "tests/tracks/track_fixtures.h"

namespace kart {
namespace {

using test::stadium;
using test::stateAt;
using test::worstViolation;
using Fixture = test::OcpFixture;

TEST(Rk4, SensitivitiesMatchFiniteDifferences) {
  const Fixture f(Track("circle", test::circlePoints(15.0, 300, 3.0, 3.0)));
  StateVector x;
  x << 7.0, 0.3, 0.6, 0.1, 0.5, 1.0, 0.12, 0.4, 0.2;
  InputVector u;
  u << 0.5, -0.2, 0.3, 0.05;
  for (const int steps : {1, 3}) {
    StateJacobian a;
    InputJacobian b;
    integrateRk4(f.dynamics, 2.0, 0.9, steps, x, u, &a, &b);
    const Eigen::MatrixXd numeric_a = centralDifferenceJacobian(
        [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
          return integrateRk4(f.dynamics, 2.0, 0.9, steps, StateVector(z), u);
        },
        Eigen::VectorXd(x));
    const Eigen::MatrixXd numeric_b = centralDifferenceJacobian(
        [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
          return integrateRk4(f.dynamics, 2.0, 0.9, steps, x, InputVector(z));
        },
        Eigen::VectorXd(u));
    EXPECT_TRUE(test::compareMatrices(a, numeric_a, test::kFiniteDifferenceTolerance));
    EXPECT_TRUE(test::compareMatrices(b, numeric_b, test::kFiniteDifferenceTolerance));
  }
}

TEST(Rk4, DefaultStepsAreCloseToAFineIntegrationWhereOneStepIsNot) {
  const Fixture f(Track("circle", test::circlePoints(15.0, 300, 3.0, 3.0)));
  StateVector x;
  x << 6.0, 0.3, 0.6, 0.1, 0.5, 1.0, 0.12, 0.4, 0.0;
  const InputVector u = InputVector::Zero();
  const StateVector fine = integrateRk4(f.dynamics, 0.0, 0.9, 400, x, u);
  const StateVector paper = integrateRk4(f.dynamics, 0.0, 0.9, 1, x, u);
  const StateVector ours = integrateRk4(f.dynamics, 0.0, 0.9, 12, x, u);  // 0.075 m steps
  EXPECT_LT((ours - fine).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_GT((paper - fine).lpNorm<Eigen::Infinity>(), 1e-2);  // stiff lateral modes at 6 m/s
  EXPECT_NEAR(fine(kTime), 0.9 / 6.0, 0.01);
  EXPECT_EQ(f.data.integrationSteps(0), 4);
  EXPECT_EQ(f.data.integrationSteps(32), 12);
}

TEST(Ocp, PaperGridHas33IntervalsOver24Metres) {
  const Fixture f(stadium());
  ASSERT_EQ(f.ocp.intervals(), 33);
  EXPECT_NEAR(f.ocp.horizon(), 24.0, 1e-12);
  EXPECT_NEAR(f.ocp.intervalLength(0), 0.3, 1e-12);
  EXPECT_NEAR(f.ocp.intervalLength(6), 0.6, 1e-12);
  EXPECT_NEAR(f.ocp.intervalLength(32), 0.9, 1e-12);
  OcpSettings uniform;
  uniform.uniform_intervals = 80;
  const Fixture g(stadium(), uniform);
  EXPECT_EQ(g.ocp.intervals(), 80);
  EXPECT_NEAR(g.ocp.intervalLength(40), 0.3, 1e-12);
}

TEST(Ocp, PrepareFitsTheStepsToTheGuesssSpeed) {
  OcpSettings settings;
  settings.rk4_step_per_speed_squared = 1.0 / 185.0;
  test::OcpFixture f(test::stadium(), settings);
  const int last = f.ocp.intervals() - 1;  // a 0.9 m interval
  ASSERT_NEAR(f.ocp.intervalLength(last), 0.9, 1e-12);
  EXPECT_EQ(f.data.integrationSteps(last), 12);  // 0.075 m steps before any prepare()
  f.ocp.prepare(f.data, f.ocp.coldStart(stateAt(12.0)));
  // 1/185 * 12^2 = 0.78 m: two steps; the first 0.3 m interval one.
  EXPECT_EQ(f.data.integrationSteps(last), 2);
  EXPECT_EQ(f.data.integrationSteps(0), 1);
  f.ocp.prepare(f.data, f.ocp.coldStart(stateAt(3.0)));  // slow: the stiff modes want 0.075 m again
  EXPECT_EQ(f.data.integrationSteps(last), 12);
  // And the steps it picks keep the shooting close to a fine integration at speed.
  f.ocp.prepare(f.data, f.ocp.coldStart(stateAt(12.0)));
  StateVector x = stateAt(12.0);
  x(kSteer) = 0.1;
  x(kVy) = 0.2;
  const InputVector u = InputVector::Zero();
  const StateVector coarse = f.ocp.shoot(f.data, 110.0, last, x, u);
  const StateVector fine = integrateRk4(f.dynamics, 110.0 + f.ocp.nodeOffset(last), 0.9, 200, x, u);
  EXPECT_TRUE(test::compareMatrices(coarse, fine, 1e-3));
}

TEST(Ocp, EachSolvesDataIsItsOwnAndRefusedByAnotherOcp) {
  OcpSettings settings;
  settings.rk4_step_per_speed_squared = 1.0 / 185.0;
  test::OcpFixture f(test::stadium(), settings), g(test::stadium(), settings);
  const int last = f.ocp.intervals() - 1;
  OcpData fast = f.ocp.createData(), slow = f.ocp.createData();
  f.ocp.prepare(fast, f.ocp.coldStart(stateAt(12.0)));
  f.ocp.prepare(slow, f.ocp.coldStart(stateAt(3.0)));
  EXPECT_EQ(fast.integrationSteps(last), 2);  // one problem, two solves' data apart
  EXPECT_EQ(slow.integrationSteps(last), 12);
  EXPECT_EQ(fast.owner(), &f.ocp);
  EXPECT_THROW(g.ocp.prepare(fast, g.ocp.coldStart(stateAt(12.0))), std::invalid_argument);
  RtiOcpSolver rti;
  EXPECT_THROW(rti.prepare(g.ocp, fast, 0.0, g.ocp.coldStart(stateAt(12.0))),
               std::invalid_argument);
}

TEST(Ocp, TimeCurvatureMatchesSecondDifferences) {
  const Fixture f(stadium());
  StateVector x = stateAt(9.0);
  x(kVy) = 0.4;
  x(kEpsi) = 0.2;
  x(kEy) = 0.7;
  for (const double s0 : {10.0, 125.0}) {  // on the straight, and into the turn
    const int j = 12;
    const double kappa = f.track.curvature(s0 + f.ocp.nodeOffset(j));
    const auto time = [&](const Eigen::Vector4d& q) {
      return f.ocp.intervalLength(j) * (1.0 - kappa * q(3)) /
             (q(0) * std::cos(q(2)) - q(1) * std::sin(q(2)));
    };
    Eigen::Vector4d q;
    for (int a = 0; a < 4; ++a) q(a) = x(Ocp::kTimeStates[a]);
    const Eigen::Matrix4d analytic = f.ocp.timeCurvature(s0, j, x);
    const double h = 1e-4;
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        const Eigen::Vector4d ea = h * Eigen::Vector4d::Unit(a), eb = h * Eigen::Vector4d::Unit(b);
        const double fd =
            (time(q + ea + eb) - time(q + ea - eb) - time(q - ea + eb) + time(q - ea - eb)) /
            (4.0 * h * h);
        EXPECT_NEAR(analytic(a, b), fd, 1e-6) << a << ", " << b << " at s0 " << s0;
      }
    }
    EXPECT_GT(analytic(0, 0), 0.0);  // convex in vx: going faster costs ever less time
  }
}

TEST(Ocp, StageWeightsOnLateralVelocityAndTorqueVectoringAreInCostAndGradient) {
  OcpSettings settings;
  settings.weights.torque_vectoring = 0.3;
  test::OcpFixture f(test::stadium(), settings);
  const OcpTrajectory base = f.ocp.coldStart(test::stateAt(6.0));
  OcpTrajectory moved = base;
  moved.x[5](kTv) = 0.8;
  moved.x[7](kVy) = -0.4;
  const double expected = 0.5 * 0.3 * 0.8 * 0.8 + 0.5 * settings.weights.lateral_velocity * 0.16;
  EXPECT_NEAR(f.ocp.cost(f.data, 20.0, moved) - f.ocp.cost(f.data, 20.0, base), expected, 1e-12);
  std::vector<StateVector> gx(moved.x.size());
  std::vector<InputVector> gu(moved.u.size());
  f.ocp.costGradient(f.data, 20.0, moved, gx, gu);
  EXPECT_NEAR(gx[5](kTv), 0.3 * 0.8, 1e-12);
  EXPECT_NEAR(gx[7](kVy), settings.weights.lateral_velocity * -0.4, 1e-12);
}

TEST(Ocp, ShiftingByNothingKeepsTheTrajectoryAndRebasesTime) {
  const Fixture f(stadium());
  OcpTrajectory trajectory = f.ocp.coldStart(stateAt(8.0));
  const OcpTrajectory same = f.ocp.shifted(trajectory, 0.0);
  for (int j = 0; j <= f.ocp.intervals(); ++j) {
    EXPECT_TRUE(test::compareMatrices(same.x[j], trajectory.x[j], 1e-12));
  }
  const OcpTrajectory moved = f.ocp.shifted(trajectory, 1.2);
  EXPECT_EQ(moved.x[0](kTime), 0.0);
  EXPECT_NEAR(moved.x[5](kTime), f.ocp.nodeOffset(5) / 8.0, 1e-12);
}

/// The 300 m straight the receding-horizon tests drive down.
Track longStraight() { return Track("long", test::stadiumPoints(300.0, 12.0, 0.5)); }

/// Receding horizon with Ipopt down longStraight() from s = 5 m at `x`, each new state taken
/// from the last plan 50 ms on (on the centre line, straight ahead), for at most `steps`
/// solves or until s = 250 m. `planned(s, x, plan)` sees every solve's plan, `reached(x)`
/// every new state; `x` ends as the last state.
template <class Planned, class Reached>
void driveDownTheStraight(const Ocp& ocp, StateVector& x, int steps, Planned planned,
                          Reached reached) {
  IpoptOcpSolver solver(test::untimedIpopt());
  double s = 5.0;
  std::optional<OcpSolution> warm;
  for (int k = 0; k < steps && s < 250.0; ++k) {
    const SolveResult result = solver.solve(ocp, s, x, warm ? &*warm : nullptr);
    ASSERT_EQ(result.status, SolveStatus::kSolved) << "at s = " << s;
    planned(s, x, result.solution.primal);
    const StateVector next = ocp.stateAtTime(result.solution.primal, 0.05);
    const double travelled = next(kVx) * 0.05;
    warm = shiftedSolution(ocp, result.solution, travelled);
    s += travelled;
    x = next;
    x(kTime) = 0.0;
    reached(x);
  }
}

TEST(IpoptOcpSolver, OnAStraightAcceleratesToTheSpeedBound) {
  // The commanded acceleration ramps up and the kart reaches vx_max, and never passes it.
  const Fixture f(longStraight());
  StateVector x = stateAt(10.0);
  double fastest = 0.0, strongest = 0.0;
  driveDownTheStraight(
      f.ocp, x, 120,
      [&](double s, const StateVector& x0, const OcpTrajectory& plan) {
        EXPECT_LT(worstViolation(f, s, x0, plan), 1e-6);
      },
      [&](const StateVector& reached) {
        fastest = std::max(fastest, reached(kVx));
        strongest = std::max(strongest, reached(kAcc));
      });
  const double vx_max = f.ocp.settings().bounds.vx_max;
  EXPECT_NEAR(fastest, vx_max, 1e-3);
  EXPECT_LE(fastest, vx_max + 1e-6);
  EXPECT_GT(strongest, 1.0);
  EXPECT_NEAR(x(kEy), 0.0, 1e-3);
}

/// A speed limit a test sets.
struct SetLimit final : SpeedLimit {
  double vx_max = 0.0;
  double vxMax() const override { return vx_max; }
};

TEST(Ocp, TheSpeedBoundIsTheSpeedLimitsAsItIsAtEachQuery) {
  const test::OcpFixture plain;
  SetLimit limit;
  const Ocp ocp(OcpSettings{}, plain.dynamics, plain.reference, plain.params,
                OcpOptions{.speed_limit = &limit});
  const OcpBounds& b = ocp.settings().bounds;
  limit.vx_max = 9.0;
  EXPECT_EQ(ocp.stateBounds().upper(kVx), 9.0);
  limit.vx_max = 11.5;  // raised between two solves
  EXPECT_EQ(ocp.stateBounds().upper(kVx), 11.5);
  limit.vx_max = b.vx_max + 5.0;  // never above the OCP's own
  EXPECT_EQ(ocp.stateBounds().upper(kVx), b.vx_max);
  limit.vx_max = 0.5 * b.vx_min;  // nor below room above the floor
  EXPECT_EQ(ocp.stateBounds().upper(kVx), 2.0 * b.vx_min);
  // Every other bound is the OCP's.
  const Box<kStateSize> bounds = ocp.stateBounds(), own = plain.ocp.stateBounds();
  EXPECT_TRUE(bounds.lower == own.lower);
  EXPECT_TRUE(bounds.upper.tail<kStateSize - 1>() == own.upper.tail<kStateSize - 1>());
}

TEST(IpoptOcpSolver, OnAStraightTheKartHoldsTheSpeedLimitAndFollowsItWhenItRises) {
  // As OnAStraightAcceleratesToTheSpeedBound, with a limit of 9 m/s that rises to 10.5 m/s
  // once the kart has held 9 m/s for 20 steps.
  const Fixture f(longStraight());
  SetLimit limit;
  limit.vx_max = 9.0;
  const Ocp ocp(OcpSettings{}, f.dynamics, f.reference, f.params,
                OcpOptions{.speed_limit = &limit});
  StateVector x = stateAt(7.0);
  double fastest_before = 0.0, fastest_after = 0.0;
  int held = 0;
  driveDownTheStraight(
      ocp, x, 200, [](double, const StateVector&, const OcpTrajectory&) {},
      [&](const StateVector& reached) {
        if (limit.vx_max == 9.0) {
          fastest_before = std::max(fastest_before, reached(kVx));
          if (reached(kVx) > 9.0 - 1e-3 && ++held == 20) limit.vx_max = 10.5;
        } else {
          fastest_after = std::max(fastest_after, reached(kVx));
        }
      });
  ASSERT_EQ(held, 20);
  EXPECT_LE(fastest_before, 9.0 + 1e-6);
  EXPECT_NEAR(fastest_after, 10.5, 1e-3);
  EXPECT_LE(fastest_after, 10.5 + 1e-6);
}

TEST(IpoptOcpSolver, SolutionInATurnSatisfiesEveryConstraint) {
  const Fixture f(stadium());
  IpoptOcpSolver solver(test::untimedIpopt());
  const double s0 = 110.0;  // the end of the straight, a 12 m half circle ahead
  StateVector x0 = stateAt(9.0);
  x0(kEy) = -0.5;
  const SolveResult result = solver.solve(f.ocp, s0, x0, nullptr);
  ASSERT_EQ(result.status, SolveStatus::kSolved) << toString(result.status);
  EXPECT_LT(worstViolation(f, s0, x0, result.solution.primal), 1e-6);
  EXPECT_NEAR(result.cost, f.ocp.cost(f.data, s0, result.solution.primal), 1e-9);
  // It steers left into the turn.
  double most_left = 0.0;
  for (const StateVector& x : result.solution.primal.x) most_left = std::max(most_left, x(kSteer));
  EXPECT_GT(most_left, 0.05);
}

TEST(Ocp, PredictionFromTheMeasurementLandsOnThePlansNodes) {
  // At a converged plan the shooting gaps are closed, so integrating the plan's inputs from
  // x0 reaches each node's state when the clock reaches that node's time; between nodes
  // it matches a fine integration of the interval cut at that time.
  const Fixture f(stadium());
  IpoptOcpSolver solver(test::untimedIpopt());
  const double s0 = 110.0;
  const StateVector x0 = stateAt(9.0);
  const SolveResult result = solver.solve(f.ocp, s0, x0, nullptr);
  ASSERT_EQ(result.status, SolveStatus::kSolved);
  const OcpTrajectory& plan = result.solution.primal;
  for (const int j : {1, 2, 7, 20}) {
    const StateVector predicted = f.ocp.predict(f.data, s0, x0, plan, plan.x[j](kTime));
    EXPECT_NEAR(predicted(kTime), plan.x[j](kTime), 1e-7);  // Ipopt's constraint tolerance
    EXPECT_TRUE(test::compareMatrices(predicted, plan.x[j], 1e-5)) << "node " << j;
  }
  // 50 ms on: node 1 is 0.3 m (~33 ms) in, so the cut falls inside interval 1.
  const StateVector at_period = f.ocp.predict(f.data, s0, x0, plan, 0.05);
  ASSERT_GT(at_period(kTime), plan.x[1](kTime));
  ASSERT_LT(0.05, plan.x[2](kTime));
  EXPECT_NEAR(at_period(kTime), 0.05, 1e-8);  // the cut is linear in time over one 7.5 cm step
  double length = 0.0;  // bisect the length into interval 1 at which t = 50 ms, finely
  for (double lo = 0.0, hi = f.ocp.intervalLength(1); hi - lo > 1e-12;) {
    length = 0.5 * (lo + hi);
    const StateVector x =
        integrateRk4(f.dynamics, s0 + f.ocp.nodeOffset(1), length, 200, plan.x[1], plan.u[1]);
    (x(kTime) < 0.05 ? lo : hi) = length;
  }
  const StateVector fine =
      integrateRk4(f.dynamics, s0 + f.ocp.nodeOffset(1), length, 200, plan.x[1], plan.u[1]);
  EXPECT_TRUE(test::compareMatrices(at_period, fine, 1e-5));
  // Past the horizon: the last state.
  EXPECT_TRUE(
      test::compareMatrices(f.ocp.predict(f.data, s0, x0, plan, 100.0), plan.x.back(), 1e-5));
}

TEST(IpoptOcpSolver, WarmStartNeedsFewerIterationsThanCold) {
  const Fixture f(stadium());
  IpoptOcpSolver solver(test::untimedIpopt());
  const double s0 = 105.0;
  const StateVector x0 = stateAt(10.0);
  const SolveResult first = solver.solve(f.ocp, s0, x0, nullptr);
  ASSERT_EQ(first.status, SolveStatus::kSolved);
  // One control period later (~0.5 m on), from the predicted state there.
  const double distance = 0.5;
  const OcpSolution warm = shiftedSolution(f.ocp, first.solution, distance);
  StateVector x1 = warm.primal.x[0];
  const SolveResult warm_result = solver.solve(f.ocp, s0 + distance, x1, &warm);
  const SolveResult cold_result = solver.solve(f.ocp, s0 + distance, x1, nullptr);
  ASSERT_EQ(warm_result.status, SolveStatus::kSolved);
  ASSERT_EQ(cold_result.status, SolveStatus::kSolved);
  EXPECT_LT(warm_result.iterations, cold_result.iterations);
  EXPECT_NEAR(warm_result.cost, cold_result.cost, 1e-4 * std::abs(cold_result.cost));
}

TEST(IpoptOcpSolver, ExactHessianReachesTheGaussNewtonSolution) {
  const Fixture f(stadium());
  const double s0 = 110.0;
  const StateVector x0 = stateAt(11.0);
  IpoptSolverSettings tight;  // both to a tight tolerance: the same point, two ways
  tight.tolerance = 1e-8;
  tight.max_iterations = 300;
  tight.max_seconds = 600.0;
  tight.exact_rescue = false;
  IpoptOcpSolver gauss_newton(tight);
  const SolveResult reference = gauss_newton.solve(f.ocp, s0, x0, nullptr);
  ASSERT_EQ(reference.status, SolveStatus::kSolved);
  IpoptSolverSettings settings = tight;
  settings.hessian = IpoptHessian::kExact;
  IpoptOcpSolver solver(settings);
  const SolveResult result = solver.solve(f.ocp, s0, x0, nullptr);
  ASSERT_EQ(result.status, SolveStatus::kSolved);
  EXPECT_NEAR(result.cost, reference.cost, 1e-4 * std::abs(reference.cost));
  for (int j = 0; j <= f.ocp.intervals(); ++j) {
    EXPECT_NEAR(result.solution.primal.x[j](kVx), reference.solution.primal.x[j](kVx), 1e-3);
  }
}

}  // namespace
}  // namespace kart
