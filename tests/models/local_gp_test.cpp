// The nearest-neighbour local GP: equal to the SoD GP when it takes every point, its
// Jacobian against finite differences, and the workspace's reuse of a neighbour set.

#include "models/local_gp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "common/finite_difference.h"
#include "tests/test_util/numeric_assertions.h"

namespace kart {
namespace {

struct Data {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
};

Data sample(int n, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-2.0, 2.0);
  Data d{Eigen::MatrixXd(n, 6), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 6; ++j) d.x(i, j) = uniform(random);
    d.y(i) = std::sin(d.x(i, 0)) + 0.5 * d.x(i, 1) * d.x(i, 2) - 0.2 * d.x(i, 5);
  }
  return d;
}

SeArdHyperparameters hyper() {
  Eigen::VectorXd l(6);
  l << 1.0, 1.5, 0.8, 2.0, 3.0, 1.2;
  return {l, 1.2, 0.15};
}

TEST(NearestNeighbourGp, WithEveryPointItIsTheFullGp) {
  const Data d = sample(80, 1);
  const GaussianProcess full(d.x, d.y, hyper(), 0.1);
  const NearestNeighbourGp local(d.x, d.y, hyper(), 0.1, 80);
  LocalGpWorkspace workspace;
  for (unsigned k = 0; k < 5; ++k) {
    const Eigen::VectorXd x = sample(1, 10 + k).x.row(0).transpose();
    Eigen::VectorXd g_full, g_local;
    EXPECT_NEAR(local.mean(x, workspace, &g_local), full.mean(x, &g_full), 1e-9);
    EXPECT_TRUE(test::compareMatrices(g_local, g_full, 1e-9));
    Eigen::VectorXd v_full, v_local;
    EXPECT_NEAR(local.variance(x, workspace, &v_local), full.variance(x, &v_full), 1e-9);
    EXPECT_TRUE(test::compareMatrices(v_local, v_full, 1e-9));
  }
  EXPECT_EQ(workspace.factorisations, 1);  // one neighbour set: factorised once
}

TEST(NearestNeighbourGp, LargerSetsThanTheKernelCacheGiveTheGpOnTheNeighbours) {
  // Above kPrecomputedKernelRows the neighbour set's kernel is evaluated, not gathered.
  const int n = static_cast<int>(NearestNeighbourGp::kPrecomputedKernelRows) + 52;
  const Data d = sample(n, 4);
  const NearestNeighbourGp local(d.x, d.y, hyper(), 0.1, 40);
  LocalGpWorkspace workspace;
  const Eigen::VectorXd x = sample(1, 21).x.row(0).transpose();
  Eigen::VectorXd g_local, g_direct;
  const double mean = local.mean(x, workspace, &g_local);
  Eigen::MatrixXd xs(40, 6);
  Eigen::VectorXd ys(40);
  for (int a = 0; a < 40; ++a) {
    xs.row(a) = d.x.row(workspace.neighbours[a]);
    ys(a) = d.y(workspace.neighbours[a]);
  }
  const GaussianProcess direct(xs, ys, hyper(), 0.1);
  EXPECT_NEAR(mean, direct.mean(x, &g_direct), 1e-9);
  EXPECT_TRUE(test::compareMatrices(g_local, g_direct, 1e-9));
}

TEST(NearestNeighbourGp, TakesTheNearestInTheLengthscaleMetricAndReusesTheSet) {
  const Data d = sample(300, 2);
  for (const NeighbourSearch search : {NeighbourSearch::kTree, NeighbourSearch::kExhaustive}) {
    SCOPED_TRACE(search == NeighbourSearch::kTree ? "k-d tree" : "exhaustive");
    const NearestNeighbourGp local(d.x, d.y, hyper(), 0.0, 30, search);
    EXPECT_EQ(local.exhaustiveSearch(), search == NeighbourSearch::kExhaustive);
    LocalGpWorkspace workspace;
    const Eigen::VectorXd x = d.x.row(7).transpose();
    local.mean(x, workspace);
    ASSERT_EQ(workspace.neighbours.size(), 30u);
    // The neighbours are exactly the 30 smallest weighted distances.
    std::vector<std::pair<double, Eigen::Index>> distances;
    for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
      distances.emplace_back(
          ((d.x.row(i).transpose() - x).cwiseQuotient(hyper().lengthscales)).squaredNorm(), i);
    }
    std::sort(distances.begin(), distances.end());
    std::vector<Eigen::Index> expected;
    expected.reserve(30);
    for (int i = 0; i < 30; ++i) expected.push_back(distances[i].second);
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(workspace.neighbours, expected);
    // A tiny move keeps the set: no new factorisation.
    local.mean(x + Eigen::VectorXd::Constant(6, 1e-6), workspace);
    EXPECT_EQ(workspace.factorisations, 1);
    local.mean(-x, workspace);
    EXPECT_EQ(workspace.factorisations, 2);
  }
}

// A query walking in small steps changes its set by a few points at a time: those sets'
// factors are updated from the last one's, and give the GP of a fresh factorisation, with
// the kernel gathered from the cache or evaluated (a set above kPrecomputedKernelRows), and
// with points inserted, discounted and removed under the walk.
TEST(NearestNeighbourGp, AnUpdatedFactorGivesTheGpOfAFreshFactorisation) {
  for (const int n : {600, static_cast<int>(NearestNeighbourGp::kPrecomputedKernelRows) + 100}) {
    SCOPED_TRACE(n);
    const Data d = sample(n, 21);
    NearestNeighbourGp local(d.x, d.y, hyper(), 0.1, 50, NeighbourSearch::kExhaustive, n + 50);
    LocalGpWorkspace walking;
    local.reserve(walking);
    const Eigen::VectorXd from = Eigen::VectorXd::Constant(6, -1.0);
    const Eigen::VectorXd to = Eigen::VectorXd::Constant(6, 1.0);
    const int steps = 300;
    long checked = 0;
    for (int step = 0; step <= steps; ++step) {
      const Eigen::VectorXd x = from + (to - from) * step / steps;
      if (step % 25 == 10) {  // the model learns under the walk
        const Eigen::VectorXd near = x + Eigen::VectorXd::Constant(6, 0.05);
        local.insert(near.data(), 0.3);
        local.discount(walking.rows.front(), 4.0, 100.0);
        local.remove(walking.rows.back());
      }
      if (!local.select(x, walking)) continue;
      LocalGpWorkspace fresh;
      local.select(x, fresh);
      ASSERT_EQ(fresh.neighbours, walking.neighbours);
      Eigen::VectorXd g_walking(6), g_fresh(6), v_walking(6), v_fresh(6);
      EXPECT_NEAR(walking.mean(x.data(), g_walking.data()), fresh.mean(x.data(), g_fresh.data()),
                  1e-10);
      EXPECT_TRUE(test::compareMatrices(g_walking, g_fresh, 1e-9));
      EXPECT_NEAR(walking.variance(x.data(), v_walking.data()),
                  fresh.variance(x.data(), v_fresh.data()), 1e-10);
      EXPECT_TRUE(test::compareMatrices(v_walking, v_fresh, 1e-9));
      ++checked;
    }
    // Most new sets were updates; every kRefactorisationPeriod-th and the first are fresh.
    EXPECT_GT(checked, 100);
    EXPECT_GT(walking.updates, walking.factorisations / 2);
    EXPECT_LT(walking.updates, walking.factorisations);
  }
}

TEST(NearestNeighbourGp, TheTreeAndTheExhaustiveSearchFindTheSameSets) {
  const Data d = sample(700, 5);
  const NearestNeighbourGp tree(d.x, d.y, hyper(), 0.0, 50, NeighbourSearch::kTree);
  const NearestNeighbourGp exhaustive(d.x, d.y, hyper(), 0.0, 50, NeighbourSearch::kExhaustive);
  // The default: exhaustive up to its size limit.
  EXPECT_TRUE(NearestNeighbourGp(d.x, d.y, hyper(), 0.0, 50).exhaustiveSearch());
  std::mt19937 random(9);
  std::uniform_real_distribution<double> uniform(-2.5, 2.5);
  LocalGpWorkspace a, b;
  for (int k = 0; k < 200; ++k) {
    Eigen::VectorXd x(6);
    for (int i = 0; i < 6; ++i) x(i) = uniform(random);
    const double mean_tree = tree.mean(x, a);
    const double mean_exhaustive = exhaustive.mean(x, b);
    ASSERT_EQ(a.neighbours, b.neighbours) << k;
    EXPECT_DOUBLE_EQ(mean_tree, mean_exhaustive);
  }
  // Small moves, as between solves, where the exhaustive search takes its candidates from
  // within the previous set's reach: the same sets as the tree's and as a fresh search's.
  std::normal_distribution<double> move(0.0, 0.05);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  for (int k = 0; k < 300; ++k) {
    for (int i = 0; i < 6; ++i) x(i) += move(random);
    tree.select(x, a);
    exhaustive.select(x, b);
    LocalGpWorkspace fresh;
    exhaustive.select(x, fresh);
    ASSERT_EQ(a.neighbours, b.neighbours) << k;
    ASSERT_EQ(fresh.neighbours, b.neighbours) << k;
  }
}

TEST(NearestNeighbourGp, AWorkspaceTakenToAnotherGpFindsThatGpsSet) {
  // The previous set's indices may not be this GP's points (a larger set's): searched anew.
  const Data large = sample(700, 5), small = sample(80, 6);
  const NearestNeighbourGp big(large.x, large.y, hyper(), 0.0, 50, NeighbourSearch::kExhaustive);
  const NearestNeighbourGp little(small.x, small.y, hyper(), 0.0, 50, NeighbourSearch::kExhaustive);
  const Eigen::VectorXd x = sample(1, 30).x.row(0).transpose();
  LocalGpWorkspace moved, fresh;
  big.select(x, moved);
  ASSERT_GE(moved.neighbours.back(), 80);
  little.select(x, moved);
  little.select(x, fresh);
  EXPECT_EQ(moved.neighbours, fresh.neighbours);
}

TEST(NearestNeighbourGp, AnyInputSizeAndSetsOfAnySize) {
  // Three inputs (not the acceleration models' six, so the mean's generic path) and sets of
  // 7 and 13 points (not whole blocks of LocalGpWorkspace::kMeanRowBlock: padded rows).
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-2.0, 2.0);
  Eigen::MatrixXd x(60, 3);
  Eigen::VectorXd y(60);
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 3; ++j) x(i, j) = uniform(random);
    y(i) = std::cos(x(i, 0)) - 0.3 * x(i, 1) * x(i, 2);
  }
  const SeArdHyperparameters h{Eigen::Vector3d(0.9, 1.4, 0.7), 1.1, 0.2};
  const Eigen::VectorXd query = Eigen::Vector3d(0.2, -0.5, 0.4);
  for (const int t_nn : {7, 13}) {
    const NearestNeighbourGp local(x, y, h, 0.2, t_nn);
    LocalGpWorkspace workspace;
    Eigen::VectorXd g_local, g_direct;
    const double mean = local.mean(query, workspace, &g_local);
    EXPECT_EQ(workspace.scaled_inputs.rows() % LocalGpWorkspace::kMeanRowBlock, 0);
    Eigen::MatrixXd xs(t_nn, 3);
    Eigen::VectorXd ys(t_nn);
    for (int a = 0; a < t_nn; ++a) {
      xs.row(a) = x.row(workspace.neighbours[a]);
      ys(a) = y(workspace.neighbours[a]);
    }
    const GaussianProcess direct(xs, ys, h, 0.2);
    EXPECT_NEAR(mean, direct.mean(query, &g_direct), 1e-9);
    EXPECT_NEAR(local.mean(query, workspace), mean, 1e-12);  // without the gradient
    EXPECT_TRUE(test::compareMatrices(g_local, g_direct, 1e-9));
    EXPECT_NEAR(local.variance(query, workspace), direct.variance(query), 1e-9);
  }
}

TEST(NearestNeighbourGp, MeanJacobianMatchesFiniteDifferences) {
  const Data d = sample(200, 3);
  const NearestNeighbourGp local(d.x, d.y, hyper(), 0.0, 50);
  LocalGpWorkspace workspace;
  const Eigen::VectorXd x = (Eigen::VectorXd(6) << 0.3, -0.2, 0.5, 0.1, -0.4, 0.2).finished();
  Eigen::VectorXd gradient;
  local.mean(x, workspace, &gradient);
  // Differences small enough to keep the neighbour set (checked by the factorisation count).
  const Eigen::MatrixXd numeric = centralDifferenceJacobian(
      [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
        return Eigen::VectorXd::Constant(1, local.mean(z, workspace));
      },
      x);
  EXPECT_EQ(workspace.factorisations, 1);
  EXPECT_TRUE(
      test::compareMatrices(gradient.transpose(), numeric, test::kFiniteDifferenceTolerance));
}

TEST(NearestNeighbourGp, VarianceGradientMatchesFiniteDifferences) {
  // Near the data (small variance) and between them (large), where the cautious NMPC's
  // penalty acts.
  const Data d = sample(200, 3);
  const NearestNeighbourGp local(d.x, d.y, hyper(), 0.0, 50);
  const GaussianProcess full(d.x, d.y, hyper(), 0.0);
  for (const double scale : {0.2, 1.0, 2.5}) {
    LocalGpWorkspace workspace;
    const Eigen::VectorXd x =
        scale * (Eigen::VectorXd(6) << 0.3, -0.2, 0.5, 0.1, -0.4, 0.2).finished();
    Eigen::VectorXd gradient, full_gradient;
    const double variance = local.variance(x, workspace, &gradient);
    EXPECT_GT(variance, 0.0);
    const Eigen::MatrixXd numeric = centralDifferenceJacobian(
        [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
          return Eigen::VectorXd::Constant(1, local.variance(z, workspace));
        },
        x);
    EXPECT_EQ(workspace.factorisations, 1);
    EXPECT_TRUE(
        test::compareMatrices(gradient.transpose(), numeric, test::kFiniteDifferenceTolerance));
    full.variance(x, &full_gradient);
    const Eigen::MatrixXd full_numeric = centralDifferenceJacobian(
        [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
          return Eigen::VectorXd::Constant(1, full.variance(z));
        },
        x);
    EXPECT_TRUE(test::compareMatrices(full_gradient.transpose(), full_numeric,
                                      test::kFiniteDifferenceTolerance));
  }
}

TEST(NearestNeighbourGp, AVarianceBelowItsFloorStopsEarlyAndOneAboveIsExact) {
  // The bound the cautious NMPC checks: above the floor the exact variance and gradient,
  // at or below it anything in [0, floor] with a zero gradient.
  const Data d = sample(200, 4);
  const NearestNeighbourGp local(d.x, d.y, hyper(), 0.0, 50);
  for (const double scale : {0.1, 0.5, 1.0, 2.5}) {
    LocalGpWorkspace workspace;
    const Eigen::VectorXd x =
        scale * (Eigen::VectorXd(6) << -0.3, 0.4, 0.2, -0.5, 0.3, 0.1).finished();
    local.select(x, workspace);
    double exact_gradient[6];
    const double exact = workspace.variance(x.data(), exact_gradient);
    ASSERT_GT(exact, 0.0);
    double gradient[6];
    EXPECT_EQ(workspace.variance(x.data(), gradient, 0.5 * exact), exact) << scale;
    for (int i = 0; i < 6; ++i) EXPECT_EQ(gradient[i], exact_gradient[i]) << scale;
    const double floor = 2.0 * exact;
    const double stopped = workspace.variance(x.data(), gradient, floor);
    EXPECT_GE(stopped, exact) << scale;  // the variance given fewer points
    EXPECT_LE(stopped, floor) << scale;
    for (const double g : gradient) EXPECT_EQ(g, 0.0) << scale;
  }
}

}  // namespace
}  // namespace kart
