// The structured interior-point QP solver on random strictly convex QPs of the OCP's shape
// (9 states, 4 inputs, 33 stages) with many active bounds: its (polished) solution
// satisfies the KKT conditions, equals the dense solve of the equality problem on its
// active set to 1e-6, equals Ipopt's solution with general rows (a track-like e_y + eta
// row and a random one) to 1e-6 with the same active set, and is found without a heap
// allocation; crossing bounds, unreachable bounds and a non-convex cost give a status, not
// a solution.

#include "controller/structured_qp.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "tests/controller/controller_fixtures.h"
#include "tests/controller/ipopt_qp_reference.h"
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
    EXPECT_LT(worst, 1e-6);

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

using GeneralQp = StructuredQpSolver<kNx, kNu, 2>;
void fillRandom(GeneralQp& solver, unsigned seed);

/// Fills a QP of shape `Solver` from `seed` and solves it, counting heap allocations.
template <class Solver>
void expectSolvedWithoutAllocating(unsigned seed) {
  Solver qp(kStages);
  fillRandom(qp, seed);
  const long before = test::heapAllocations();
  const QpStatus status = qp.solve(Vx::Constant(0.3));
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_EQ(status, QpStatus::kSolved);
}

TEST(StructuredQpSolver, SolvesWithoutAllocating) {
  if (!test::countingAllocations()) GTEST_SKIP() << "no allocation counter under ASan";
  expectSolvedWithoutAllocating<Qp>(9);
}

TEST(StructuredQpSolver, CrossingBoundsGiveAStatusNotASolution) {
  Qp qp(kStages);
  fillRandom(qp, 9);
  qp.setInputBounds(Vu::Constant(0.5), Vu::Constant(-0.5));  // no point satisfies them
  EXPECT_EQ(qp.solve(Vx::Constant(0.3)), QpStatus::kInfeasible);
}

/// Random convex stages, box bounds, and two general rows per stage: x(4) + u(3) in
/// [-0.6, 0.6] (as the OCP's e_y + eta) and a random row in [-0.4, 0.4]; at the terminal
/// node x(4) in [-0.6, 0.6] as a general row.
void fillRandom(GeneralQp& solver, unsigned seed) {
  test::GaussianMatrices draw(seed);
  test::fillRandomStages(solver.qp(), draw, {0.0, 0.1, 3.0, 0.05});
  solver.qp().terminalHessian() = Eigen::Matrix<double, kNx, kNx>::Identity();
  solver.qp().terminalGradient() = draw(kNx, 1);
  Vx x_lb = Vx::Constant(-1.0), x_ub = Vx::Constant(1.0);
  x_lb(8) = -GeneralQp::kInfinity;
  x_ub(8) = GeneralQp::kInfinity;
  solver.setStateBounds(x_lb, x_ub);
  solver.setInputBounds(Vu::Constant(-0.5), Vu::Constant(0.5));
  for (int k = 0; k <= kStages; ++k) {
    GeneralConstraints<kNx, kNu, 2>& g = solver.constraints(k);
    g.c.setZero();
    g.d.setZero();
    g.c(0, 4) = 1.0;
    if (k < kStages) {
      g.d(0, 3) = 1.0;
      g.c.row(1) = 0.5 * draw(1, kNx);
      g.d.row(1) = 0.5 * draw(1, kNu);
      g.lower << -0.6, -0.4;
      g.upper << 0.6, 0.4;
    } else {
      g.lower << -0.6, -1e20;
      g.upper << 0.6, 1e20;
    }
  }
}

/// -1 / +1 / 0 for z at its lower bound, upper bound or neither (within 1e-7).
int sideOf(double z, double lower, double upper) {
  return z <= lower + 1e-7 ? -1 : z >= upper - 1e-7 ? 1 : 0;
}

TEST(StructuredQpSolver, GeneralRowsMatchIpoptWithTheSameActiveSet) {
  for (unsigned seed = 11; seed < 31; ++seed) {  // measured: worst 2.2e-7 over 60 seeds
    SCOPED_TRACE(seed);
    GeneralQp qp(kStages);
    fillRandom(qp, seed);
    const Vx x0 = Vx::Constant(0.3);
    ASSERT_EQ(qp.solve(x0), QpStatus::kSolved) << qp.iterations() << " iterations";
    EXPECT_TRUE(qp.polished());
    Vx x_lb = Vx::Constant(-1.0), x_ub = Vx::Constant(1.0);
    x_lb(8) = -1e20;
    x_ub(8) = 1e20;
    const auto ipopt =
        test::solveWithIpopt(qp, x0, x_lb, x_ub, Vu(Vu::Constant(-0.5)), Vu(Vu::Constant(0.5)));
    ASSERT_TRUE(ipopt.solved);
    double worst = 0.0;
    int active = 0, general_active = 0, disagreements = 0;
    for (int k = 0; k <= kStages; ++k) {
      worst = std::max(worst, (qp.x(k) - ipopt.x[k]).cwiseAbs().maxCoeff());
      for (int i = 0; i < 8 && k > 0; ++i) {
        const int ours = sideOf(qp.x(k)(i), -1.0, 1.0);
        disagreements += ours != sideOf(ipopt.x[k](i), -1.0, 1.0);
        active += ours != 0;
      }
      const GeneralConstraints<kNx, kNu, 2>& g = qp.constraints(k);
      const Vu u_ours = k < kStages ? qp.u(k) : Vu::Zero();
      const Vu u_ipopt = k < kStages ? ipopt.u[k] : Vu::Zero();
      const Eigen::Vector2d ours = g.c * qp.x(k) + g.d * u_ours;
      const Eigen::Vector2d theirs = g.c * ipopt.x[k] + g.d * u_ipopt;
      for (int i = 0; i < 2; ++i) {
        const int side = sideOf(ours(i), g.lower(i), g.upper(i));
        disagreements += side != sideOf(theirs(i), g.lower(i), g.upper(i));
        general_active += side != 0;
        EXPECT_GE(ours(i), g.lower(i) - 1e-8);
        EXPECT_LE(ours(i), g.upper(i) + 1e-8);
      }
      if (k < kStages) {
        worst = std::max(worst, (qp.u(k) - ipopt.u[k]).cwiseAbs().maxCoeff());
        for (int i = 0; i < kNu; ++i) {
          const int side = sideOf(qp.u(k)(i), -0.5, 0.5);
          disagreements += side != sideOf(ipopt.u[k](i), -0.5, 0.5);
          active += side != 0;
        }
      }
    }
    EXPECT_LT(worst, 1e-6);
    EXPECT_EQ(disagreements, 0);
    EXPECT_GT(active, 20) << "the QP should have many active bounds";
    EXPECT_GT(general_active, 5) << "and many active general rows";
  }
}

TEST(StructuredQpSolver, GeneralRowsSolveWithoutAllocating) {
  if (!test::countingAllocations()) GTEST_SKIP() << "no allocation counter under ASan";
  expectSolvedWithoutAllocating<GeneralQp>(21);
}

TEST(StructuredQpSolver, BoundsTheDynamicsCannotReachGiveInfeasible) {
  Qp qp(kStages);
  fillRandom(qp, 9);
  // x_1 = A x0 + B u0 + b with |u0| <= 0.5 cannot get from x0 = 20 into [-1, 1].
  EXPECT_EQ(qp.solve(Vx::Constant(20.0)), QpStatus::kInfeasible);
}

TEST(StructuredQpSolver, AnUnboundedCostGivesNonConvex) {
  Qp qp(kStages);
  fillRandom(qp, 9);
  qp.setStateBounds(Vx::Constant(-Qp::kInfinity), Vx::Constant(Qp::kInfinity));
  qp.setInputBounds(Vu::Constant(-Qp::kInfinity), Vu::Constant(Qp::kInfinity));
  qp.qp().stage(5).r_uu = -Eigen::Matrix<double, kNu, kNu>::Identity();  // unbounded below
  EXPECT_EQ(qp.solve(Vx::Constant(0.3)), QpStatus::kNonConvex);
}

}  // namespace
}  // namespace kart
