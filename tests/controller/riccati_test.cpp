// The Riccati recursion against a dense KKT solve of the same LQ problem, at the OCP's size
// (9 states, 4 inputs, 33 stages), without a heap allocation, and its refusal of problems
// not convex in the inputs.

#include "controller/riccati.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "tests/controller/controller_fixtures.h"
#include "tests/test_util/allocation_counter.h"

namespace kart {
namespace {

constexpr int kNx = 9, kNu = 4, kStages = 33;
using Solver = RiccatiSolver<kNx, kNu>;

/// A random strictly convex LQ problem with stable-ish dynamics.
void fillRandom(Solver& solver, unsigned seed) {
  test::GaussianMatrices draw(seed);
  test::fillRandomStages(solver, draw, {0.5, 0.0, 1.0, 0.1});
  const Eigen::MatrixXd root = draw(kNx, kNx);
  solver.terminalHessian() = root * root.transpose();
  solver.terminalGradient() = draw(kNx, 1);
}

/// The same problem as one dense KKT system over w = [x_0..x_N, u_0..u_{N-1}] with the
/// constraints x0 - x_0 = 0 and A x_k + B u_k + b - x_{k+1} = 0; returns [w; multipliers].
Eigen::VectorXd denseSolution(const Solver& solver, const Eigen::Matrix<double, kNx, 1>& x0) {
  const int n = solver.stages();
  const int nw = (n + 1) * kNx + n * kNu, nc = (n + 1) * kNx;
  const auto xi = [&](int k) { return k * kNx; };
  const auto ui = [&](int k) { return (n + 1) * kNx + k * kNu; };
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nw + nc, nw + nc);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nw + nc);
  for (int k = 0; k < n; ++k) {
    const LqStage<kNx, kNu>& s = solver.stage(k);
    kkt.block(xi(k), xi(k), kNx, kNx) = s.q_xx;
    kkt.block(ui(k), ui(k), kNu, kNu) = s.r_uu;
    kkt.block(ui(k), xi(k), kNu, kNx) = s.s_ux;
    kkt.block(xi(k), ui(k), kNx, kNu) = s.s_ux.transpose();
    rhs.segment(xi(k), kNx) = -s.q_x;
    rhs.segment(ui(k), kNu) = -s.r_u;
    const int row = nw + (k + 1) * kNx;
    kkt.block(row, xi(k), kNx, kNx) = s.a;
    kkt.block(row, ui(k), kNx, kNu) = s.b;
    kkt.block(row, xi(k + 1), kNx, kNx) = -Eigen::MatrixXd::Identity(kNx, kNx);
    rhs.segment(row, kNx) = -s.offset;
  }
  kkt.block(xi(n), xi(n), kNx, kNx) = solver.terminalHessian();
  rhs.segment(xi(n), kNx) = -solver.terminalGradient();
  kkt.block(nw, xi(0), kNx, kNx) = -Eigen::MatrixXd::Identity(kNx, kNx);
  rhs.segment(nw, kNx) = -x0;
  kkt.topRightCorner(nw, nc) = kkt.bottomLeftCorner(nc, nw).transpose();
  return kkt.partialPivLu().solve(rhs);
}

TEST(RiccatiSolver, MatchesADenseKktSolveAtTheOcpsSize) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    Solver solver(kStages);
    fillRandom(solver, seed);
    Eigen::Matrix<double, kNx, 1> x0 = Eigen::Matrix<double, kNx, 1>::LinSpaced(-1.0, 1.0);
    ASSERT_TRUE(solver.solve(x0));
    const Eigen::VectorXd dense = denseSolution(solver, x0);
    const int n = kStages, nw = (n + 1) * kNx + n * kNu;
    double worst_primal = 0.0, worst_dual = 0.0, scale = 1.0;
    for (int k = 0; k <= n; ++k) {
      worst_primal =
          std::max(worst_primal, (solver.x(k) - dense.segment(k * kNx, kNx)).cwiseAbs().maxCoeff());
      worst_dual = std::max(
          worst_dual, (solver.lambda(k) - dense.segment(nw + k * kNx, kNx)).cwiseAbs().maxCoeff());
      scale = std::max(scale, dense.segment(nw + k * kNx, kNx).cwiseAbs().maxCoeff());
    }
    for (int k = 0; k < n; ++k) {
      worst_primal = std::max(
          worst_primal,
          (solver.u(k) - dense.segment((n + 1) * kNx + k * kNu, kNu)).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst_primal, 1e-9);
    EXPECT_LT(worst_dual, 1e-9 * scale);
    EXPECT_EQ(solver.x(0), x0);
  }
}

TEST(RiccatiSolver, SolvesWithoutAllocating) {
  Solver solver(kStages);
  fillRandom(solver, 5);
  const Eigen::Matrix<double, kNx, 1> x0 = Eigen::Matrix<double, kNx, 1>::Ones();
  if (!test::countingAllocations()) GTEST_SKIP() << "no allocation counter under ASan";
  const long before = test::heapAllocations();
  const bool solved = solver.solve(x0);
  const long during = test::heapAllocations() - before;
  ASSERT_TRUE(solved);
  EXPECT_EQ(during, 0);
  // The counter counts: building the dense check allocates.
  const long dense_before = test::heapAllocations();
  const Eigen::VectorXd dense = denseSolution(solver, x0);
  EXPECT_GT(test::heapAllocations() - dense_before, 0);
  EXPECT_LT((dense.head<kNx>() - x0).norm(), 1e-12);
}

TEST(RiccatiSolver, RefusesAProblemNotConvexInTheInputs) {
  Solver solver(kStages);
  fillRandom(solver, 4);
  solver.stage(20).r_uu = -10.0 * Eigen::Matrix<double, kNu, kNu>::Identity();
  EXPECT_FALSE(solver.solve(Eigen::Matrix<double, kNx, 1>::Zero()));
  EXPECT_THROW(Solver(0), std::invalid_argument);
}

}  // namespace
}  // namespace kart
