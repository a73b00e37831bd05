// The OCP's cost as a list of terms: the standard terms the settings ask for, the whole
// cost's gradient against finite differences of the cost, and a term added from outside
// (a quadratic on torque vectoring, written here and registered through OcpOptions) that
// both solvers carry without a change of theirs.

#include "controller/costs/cost_terms.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "common/finite_difference.h"
#include "controller/costs/rear_grip.h"
#include "controller/ipopt_solver.h"
#include "controller/ocp.h"
#include "controller/rti_solver.h"
#include "tests/controller/controller_fixtures.h"
#include "tests/test_util/numeric_assertions.h"

namespace kart {
namespace {

using test::stadium;
using test::stateAt;
using Fixture = test::OcpFixture;

std::vector<std::string> namesOf(const Ocp& ocp) {
  std::vector<std::string> names;
  for (const auto& term : ocp.costTerms()) names.emplace_back(term->name());
  return names;
}

/// 1/2 w tv^2 at the inner nodes, written as a least-squares residual r = sqrt(w) tv: it
/// has no constant diagonal, so the solvers take its curvature J' J from evaluate().
class TorqueVectoringSquare final : public CostTerm {
 public:
  explicit TorqueVectoringSquare(double weight) : root_(std::sqrt(weight)) {}
  std::string_view name() const override { return "tv square"; }
  CostNodes nodes() const override { return CostNodes::kInnerStages; }
  double evaluate(const CostContext&, int, const StateVector& x, const InputVector*,
                  const NodeDerivatives& out) const override {
    const double r = root_ * x(kTv);
    if (out.gradient_x != nullptr) (*out.gradient_x)(kTv) += root_ * r;
    if (out.curvature_xx != nullptr) (*out.curvature_xx)(kTv, kTv) += root_ * root_;
    return 0.5 * r * r;
  }

 private:
  double root_;
};

TEST(CostTerms, TheSettingsMakeTheStandardTermsInTheirOrder) {
  const Fixture plain(stadium());
  EXPECT_EQ(namesOf(plain.ocp),
            (std::vector<std::string>{"input rates", "state weights", "terminal"}));
  OcpSettings settings;
  settings.weights.rear_grip = 5.0;
  const Fixture grip(stadium(), settings);
  EXPECT_EQ(namesOf(grip.ocp),
            (std::vector<std::string>{"input rates", "state weights", "rear grip", "terminal"}));
  // The solvers' diagonal: the paper's input weights at every stage, the terminal weights
  // at the end.
  const OcpWeights& w = settings.weights;
  EXPECT_EQ(grip.ocp.diagonalCurvature(0).input(kDSteer), w.d_steer);
  EXPECT_EQ(grip.ocp.diagonalCurvature(3).state(kVy), w.lateral_velocity);
  EXPECT_EQ(grip.ocp.diagonalCurvature(grip.ocp.intervals()).state(kTime), w.terminal_time);
  EXPECT_EQ(grip.ocp.diagonalCurvature(grip.ocp.intervals()).input.norm(), 0.0);
}

TEST(CostTerms, TheCostsGradientIsTheFiniteDifferenceOfTheCost) {
  OcpSettings settings;
  settings.weights.rear_grip = 10.0;
  settings.weights.torque_vectoring = 0.2;
  const Fixture f(stadium(), settings);
  const int n = f.ocp.intervals();
  OcpTrajectory plan = f.ocp.coldStart(stateAt(9.0));
  for (int j = 0; j <= n; ++j) {
    plan.x[j](kYawRate) = 0.3 + 0.02 * j;
    plan.x[j](kAcc) = j % 3 == 0 ? -3.5 : 0.5;
    plan.x[j](kTv) = 0.1 * std::sin(j);
    plan.x[j](kEy) = 0.2;
    plan.x[j](kTime) += 0.01 * j;
    if (j < n) plan.u[j] << 0.3, -0.1 * j, 0.2, 0.01;
  }
  std::vector<StateVector> gx(n + 1);
  std::vector<InputVector> gu(n);
  f.ocp.costGradient(f.data, 20.0, plan, gx, gu);
  for (const int j : {0, 1, 4, n - 1, n}) {
    SCOPED_TRACE(j);
    const Eigen::MatrixXd dx = centralDifferenceJacobian(
        [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
          OcpTrajectory moved = plan;
          moved.x[j] = x;
          return Eigen::VectorXd::Constant(1, f.ocp.cost(f.data, 20.0, moved));
        },
        plan.x[j]);
    EXPECT_TRUE(test::compareMatrices(gx[j].transpose(), dx, test::kFiniteDifferenceTolerance));
    if (j == n) continue;
    const Eigen::MatrixXd du = centralDifferenceJacobian(
        [&](const Eigen::VectorXd& u) -> Eigen::VectorXd {
          OcpTrajectory moved = plan;
          moved.u[j] = u;
          return Eigen::VectorXd::Constant(1, f.ocp.cost(f.data, 20.0, moved));
        },
        plan.u[j]);
    EXPECT_TRUE(test::compareMatrices(gu[j].transpose(), du, test::kFiniteDifferenceTolerance));
  }
}

TEST(CostTerms, ATermAddedFromOutsideIsCarriedByBothSolvers) {
  const Fixture plain(stadium());
  const auto square = std::make_shared<TorqueVectoringSquare>(40.0);
  const Ocp with(OcpSettings{}, plain.dynamics, plain.reference, plain.params,
                 OcpOptions{.extra_cost_terms = {square}});
  ASSERT_EQ(namesOf(with).back(), "tv square");
  OcpData data = with.createData();
  // In the cost: its value on top of the plain cost.
  OcpTrajectory plan = with.coldStart(stateAt(8.0));
  for (int j = 0; j <= with.intervals(); ++j) plan.x[j](kTv) = 0.5;
  EXPECT_NEAR(with.cost(data, 20.0, plan) - plain.ocp.cost(plain.data, 20.0, plan),
              0.5 * 40.0 * 0.25 * (with.intervals() - 1), 1e-9);

  // Both solvers, started with the kart torque-vectoring hard, bring tv down sooner with it,
  // and agree on the solution of the NLP with the term.
  StateVector x0 = stateAt(8.0);
  x0(kTv) = 1.2;
  const auto tvSquares = [](const OcpTrajectory& t) {
    double sum = 0.0;
    for (const StateVector& x : t.x) sum += x(kTv) * x(kTv);
    return sum;
  };
  const SolveResult plain_ipopt =
      IpoptOcpSolver(test::untimedIpopt()).solve(plain.ocp, 20.0, x0, nullptr);
  const SolveResult ipopt = IpoptOcpSolver(test::untimedIpopt()).solve(with, 20.0, x0, nullptr);
  ASSERT_EQ(plain_ipopt.status, SolveStatus::kSolved);
  ASSERT_EQ(ipopt.status, SolveStatus::kSolved);
  EXPECT_LT(tvSquares(ipopt.solution.primal), 0.5 * tvSquares(plain_ipopt.solution.primal));
  RtiSolverSettings converging;
  converging.cold_iterations = 100;
  converging.step_tolerance = 1e-9;
  converging.rescue = false;
  with.prepare(data, with.coldStart(x0));
  const SolveResult rti = RtiOcpSolver(converging).solve(with, data, 20.0, x0, nullptr);
  ASSERT_EQ(rti.status, SolveStatus::kSolved);
  for (int j = 0; j <= with.intervals(); ++j) {
    EXPECT_NEAR(rti.solution.primal.x[j](kTv), ipopt.solution.primal.x[j](kTv), 2e-3) << j;
  }
  EXPECT_NEAR(rti.cost, ipopt.cost, 1e-4 * std::abs(ipopt.cost));
}

TEST(CostTerms, ATerminalTermWithoutAConstantDiagonalIsRefused) {
  class Bad final : public CostTerm {
   public:
    std::string_view name() const override { return "bad"; }
    CostNodes nodes() const override { return CostNodes::kTerminal; }
    double evaluate(const CostContext&, int, const StateVector&, const InputVector*,
                    const NodeDerivatives&) const override {
      return 0.0;
    }
  };
  const Fixture f(stadium());
  EXPECT_THROW(Ocp(OcpSettings{}, f.dynamics, f.reference, f.params,
                   OcpOptions{.extra_cost_terms = {std::make_shared<Bad>()}}),
               std::invalid_argument);
  EXPECT_THROW(Ocp(OcpSettings{}, f.dynamics, f.reference, f.params,
                   OcpOptions{.extra_cost_terms = {nullptr}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace kart
