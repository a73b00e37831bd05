// The structured interior-point QP solver on random strictly convex QPs of the OCP's shape
// (9 states, 4 inputs, 33 stages) with many active bounds: its (polished) solution
// satisfies the KKT conditions, equals the dense solve of the equality problem on its
// active set to 1e-6, and is found without a heap allocation; crossing bounds give a
// status, not a solution.

#include "controller/structured_qp.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "tests/controller/controller_fixtures.h"
#include "tests/test_util/allocation_counter.h"

namespace kart {
namespace {

constexpr int kNx = 9, kNu = 4, kStages = 33;
using Qp = StructuredQpSolver<kNx, kNu>;
using Vx = Eigen::Matrix<double, kNx, 1>;
using Vu = Eigen::Matrix<double, kNu, 1>;

/// Random convex stage terms; bounds tight enough that many are active.
void fillRandom(Qp& solver, unsigned seed) {
  test::GaussianMatrices draw(seed);
  test::fillRandomStages(solver.qp(), draw, {0.0, 0.1, 3.0, 0.05});
  solver.qp().terminalHessian() = Eigen::Matrix<double, kNx, kNx>::Identity();
  solver.qp().terminalGradient() = draw(kNx, 1);
  Vx x_lb = Vx::Constant(-1.0), x_ub = Vx::Constant(1.0);
  x_lb(8) = -Qp::kInfinity;  // one free state, as the OCP's time
  x_ub(8) = Qp::kInfinity;
  solver.setStateBounds(x_lb, x_ub);
  solver.setInputBounds(Vu::Constant(-0.5), Vu::Constant(0.5));
}

/// Which bound each variable sits on at the (polished) solution, within 1e-8: -1 lower,
/// +1 upper, 0 none, stacked x_1..x_N then u_0..u_{N-1}.
std::vector<int> activeSet(const Qp& qp) {
  std::vector<int> active;
  const auto side = [](double z, double bound) {
    return z <= -bound + 1e-8 ? -1 : z >= bound - 1e-8 ? 1 : 0;
  };
  for (int k = 1; k <= kStages; ++k) {
    for (int i = 0; i < kNx; ++i) active.push_back(i == 8 ? 0 : side(qp.x(k)(i), 1.0));
  }
  for (int k = 0; k < kStages; ++k) {
    for (int i = 0; i < kNu; ++i) active.push_back(side(qp.u(k)(i), 0.5));
  }
  return active;
}

TEST(StructuredQpSolver, SolutionSatisfiesKktAndMatchesTheDenseSolveOnItsActiveSet) {
  for (const unsigned seed : {1u, 2u, 3u, 4u}) {
    SCOPED_TRACE(seed);
    Qp qp(kStages);
    fillRandom(qp, seed);
    const Vx x0 = Vx::Constant(0.3);
    ASSERT_EQ(qp.solve(x0), QpStatus::kSolved) << qp.iterations() << " iterations";
    EXPECT_LT(qp.iterations(), 40);
    EXPECT_TRUE(qp.polished());
    const std::vector<int> active = activeSet(qp);
    const long count = std::count_if(active.begin(), active.end(), [](int a) { return a != 0; });
    EXPECT_GT(count, 20) << "the QP should have many active bounds";

    // The dense equality-constrained problem: variables x_1..x_N, u_0..u_{N-1}; the
    // dynamics and the active bounds as equalities.
    const int n = kStages, nw = n * kNx + n * kNu;
    const auto xi = [&](int k) { return (k - 1) * kNx; };  // k >= 1
    const auto ui = [&](int k) { return n * kNx + k * kNu; };
    std::vector<Eigen::VectorXd> rows;
    std::vector<double> values;
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(nw, nw);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(nw);
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n * kNx, nw);
    Eigen::VectorXd d = Eigen::VectorXd::Zero(n * kNx);
    for (int k = 0; k < n; ++k) {
      const LqStage<kNx, kNu>& s = qp.qp().stage(k);
      h.block(ui(k), ui(k), kNu, kNu) += s.r_uu;
      g.segment(ui(k), kNu) += s.r_u;
      if (k == 0) {
        g.segment(ui(k), kNu) += s.s_ux * x0;
      } else {
        h.block(xi(k), xi(k), kNx, kNx) += s.q_xx;
        h.block(ui(k), xi(k), kNu, kNx) += s.s_ux;
        h.block(xi(k), ui(k), kNx, kNu) += s.s_ux.transpose();
        g.segment(xi(k), kNx) += s.q_x;
      }
      // x_{k+1} - A x_k - B u_k = b (+ A x0 for k = 0)
      c.block(k * kNx, xi(k + 1), kNx, kNx) = Eigen::MatrixXd::Identity(kNx, kNx);
      if (k > 0) c.block(k * kNx, xi(k), kNx, kNx) = -s.a;
      c.block(k * kNx, ui(k), kNx, kNu) = -s.b;
      d.segment(k * kNx, kNx) =
          s.offset + (k == 0 ? Eigen::VectorXd(s.a * x0) : Eigen::VectorXd::Zero(kNx));
    }
    h.block(xi(n), xi(n), kNx, kNx) += qp.qp().terminalHessian();
    g.segment(xi(n), kNx) += qp.qp().terminalGradient();
    std::vector<std::pair<int, double>> fixed;
    for (int j = 0; j < nw; ++j) {
      if (active[j] != 0) fixed.emplace_back(j, j < n * kNx ? active[j] * 1.0 : active[j] * 0.5);
    }
    const int m = n * kNx + static_cast<int>(fixed.size());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nw + m, nw + m);
    Eigen::VectorXd rhs(nw + m);
    kkt.topLeftCorner(nw, nw) = h;
    kkt.block(nw, 0, n * kNx, nw) = c;
    rhs.head(nw) = -g;
    rhs.segment(nw, n * kNx) = d;
    for (std::size_t i = 0; i < fixed.size(); ++i) {
      kkt(nw + n * kNx + static_cast<int>(i), fixed[i].first) = 1.0;
      rhs(nw + n * kNx + static_cast<int>(i)) = fixed[i].second;
    }
    kkt.topRightCorner(nw, m) = kkt.bottomLeftCorner(m, nw).transpose();
    const Eigen::VectorXd dense = kkt.partialPivLu().solve(rhs);

    double worst = 0.0;
    for (int k = 1; k <= n; ++k) {
      worst = std::max(worst, (qp.x(k) - dense.segment(xi(k), kNx)).cwiseAbs().maxCoeff());
    }
    for (int k = 0; k < n; ++k) {
      worst = std::max(worst, (qp.u(k) - dense.segment(ui(k), kNu)).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-6);  // measured 1.7e-7 to 3.8e-7: the polish's multiplier / penalty

    // KKT by hand: bounds hold, multipliers are non-negative and complementary.
    for (int k = 1; k <= n; ++k) {
      EXPECT_LE(qp.x(k).head<8>().cwiseAbs().maxCoeff(), 1.0 + 1e-8);
      EXPECT_GE(qp.stateLowerMultiplier(k).minCoeff(), 0.0);
      EXPECT_GE(qp.stateUpperMultiplier(k).minCoeff(), 0.0);
      EXPECT_LT(
          qp.stateLowerMultiplier(k).head<8>().dot((qp.x(k).array() + 1.0).matrix().head<8>()),
          1e-7);
      EXPECT_LT(
          qp.stateUpperMultiplier(k).head<8>().dot((1.0 - qp.x(k).array()).matrix().head<8>()),
          1e-7);
    }
    for (int k = 0; k < n; ++k) EXPECT_LE(qp.u(k).cwiseAbs().maxCoeff(), 0.5 + 1e-8);
  }
}

TEST(StructuredQpSolver, WithoutBoundsItIsTheRiccatiSolution) {
  Qp qp(kStages);
  fillRandom(qp, 7);
  qp.setStateBounds(Vx::Constant(-Qp::kInfinity), Vx::Constant(Qp::kInfinity));
  qp.setInputBounds(Vu::Constant(-Qp::kInfinity), Vu::Constant(Qp::kInfinity));
  const Vx x0 = Vx::Constant(0.3);
  ASSERT_EQ(qp.solve(x0), QpStatus::kSolved);
  RiccatiSolver<kNx, kNu> lq = qp.qp();
  ASSERT_TRUE(lq.solve(x0));
  for (int k = 0; k < kStages; ++k) EXPECT_LT((qp.u(k) - lq.u(k)).norm(), 1e-8);
}

TEST(StructuredQpSolver, SolvesWithoutAllocating) {
  if (!test::countingAllocations()) GTEST_SKIP() << "no allocation counter under ASan";
  Qp qp(kStages);
  fillRandom(qp, 9);
  const long before = test::heapAllocations();
  const QpStatus status = qp.solve(Vx::Constant(0.3));
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_EQ(status, QpStatus::kSolved);
}

TEST(StructuredQpSolver, CrossingBoundsGiveAStatusNotASolution) {
  Qp qp(kStages);
  fillRandom(qp, 9);
  qp.setInputBounds(Vu::Constant(0.5), Vu::Constant(-0.5));  // no point satisfies them
  EXPECT_NE(qp.solve(Vx::Constant(0.3)), QpStatus::kSolved);
}

}  // namespace
}  // namespace kart
