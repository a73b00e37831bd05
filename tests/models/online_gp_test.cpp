// The local GP that learns: a set grown and shrunk point by point is the GP on the points it
// holds; a workspace notices a point written into its set; SoD's rule keeps a sample where
// the local GP is uncertain and drops one it already explains; a plant that changed makes the
// dictionary forget what the new samples contradict, so that its mean follows the new plant;
// contradicted points a little farther away weigh less (the GP with their own noise
// variance); a bias too small for any one sample to contradict is found by the running mean
// of the errors near each point, while the noise of an unchanged plant is not; a full
// dictionary forgets the oldest of a new point's neighbours; and offering samples allocates
// nothing.

#include "models/online_gp.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include "tests/test_util/allocation_counter.h"

namespace kart {
namespace {

SeArdHyperparameters hyper() {
  SeArdHyperparameters h;
  h.lengthscales = Eigen::Vector2d(0.5, 0.7);
  h.signal_std = 1.0;
  h.noise_std = 0.05;
  return h;
}

double plant(const Eigen::Vector2d& x, double offset = 0.0) {
  return std::sin(2.0 * x(0)) * std::cos(x(1)) + offset;
}

Eigen::MatrixXd randomInputs(int n, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Eigen::MatrixXd x(n, 2);
  for (int i = 0; i < n; ++i) x.row(i) << u(random), u(random);
  return x;
}

Eigen::VectorXd targetsOf(const Eigen::MatrixXd& x) {
  Eigen::VectorXd y(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) y(i) = plant(x.row(i).transpose());
  return y;
}

TEST(OnlineLocalGp, AGrownAndShrunkSetIsTheGpOnThePointsItHolds) {
  const Eigen::MatrixXd x = randomInputs(120, 1);
  const Eigen::VectorXd y = targetsOf(x);
  NearestNeighbourGp grown(x.topRows(60), y.head(60), hyper(), 0.1, 20,
                           NeighbourSearch::kExhaustive, 200);
  for (Eigen::Index i = 60; i < 120; ++i) {
    const Eigen::Vector2d p = x.row(i).transpose();
    grown.insert(p.data(), y(i));
  }
  // Remove every third of the first points: each removal moves the last row into its place.
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < 120; ++i) kept.push_back(i);
  for (Eigen::Index i = 57; i >= 0; i -= 3) {
    grown.remove(i);
    kept[static_cast<std::size_t>(i)] = kept.back();
    kept.pop_back();
  }
  ASSERT_EQ(grown.size(), static_cast<Eigen::Index>(kept.size()));
  Eigen::MatrixXd fresh_x(kept.size(), 2);
  Eigen::VectorXd fresh_y(kept.size());
  for (std::size_t a = 0; a < kept.size(); ++a) {
    fresh_x.row(static_cast<Eigen::Index>(a)) = x.row(kept[a]);
    fresh_y(static_cast<Eigen::Index>(a)) = y(kept[a]);
    EXPECT_EQ(grown.input(static_cast<Eigen::Index>(a)), x.row(kept[a]).transpose());
  }
  const NearestNeighbourGp fresh(fresh_x, fresh_y, hyper(), 0.1, 20, NeighbourSearch::kExhaustive);
  LocalGpWorkspace a, b;
  for (const Eigen::Vector2d& query :
       {Eigen::Vector2d(0.3, -0.4), Eigen::Vector2d(-1.5, 1.2), Eigen::Vector2d(1.9, 1.9)}) {
    Eigen::VectorXd ga, gb;
    EXPECT_NEAR(grown.mean(query, a, &ga), fresh.mean(query, b, &gb), 1e-10);
    EXPECT_LT((ga - gb).norm(), 1e-9);
    EXPECT_NEAR(grown.variance(query, a), fresh.variance(query, b), 1e-10);
  }
}

// The GP on every point with a noise variance of its own, computed densely: the mean and
// the latent variance at `query`.
std::pair<double, double> heteroscedasticGp(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                            const Eigen::VectorXd& noise, double output_mean,
                                            const Eigen::Vector2d& query) {
  const SeArdHyperparameters h = hyper();
  const auto kernel = [&h](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return h.signal_std * h.signal_std *
           std::exp(-0.5 * (a - b).cwiseQuotient(h.lengthscales).squaredNorm());
  };
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd k(n, n);
  Eigen::VectorXd k_star(n);
  for (Eigen::Index a = 0; a < n; ++a) {
    k_star(a) = kernel(x.row(a).transpose(), query);
    for (Eigen::Index b = 0; b < n; ++b) {
      k(a, b) = kernel(x.row(a).transpose(), x.row(b).transpose());
    }
  }
  k.diagonal() += noise;
  const Eigen::LDLT<Eigen::MatrixXd> factor(k);
  const Eigen::VectorXd centred = y.array() - output_mean;
  return {output_mean + k_star.dot(factor.solve(centred)),
          h.signal_std * h.signal_std - k_star.dot(factor.solve(k_star))};
}

TEST(OnlineLocalGp, ADiscountedPointIsTheGpWithItsOwnNoiseVariance) {
  const Eigen::MatrixXd x = randomInputs(30, 11);
  const Eigen::VectorXd y = targetsOf(x);
  const double base = hyper().noise_std * hyper().noise_std;
  // With the kernel matrix cached (room for 40) and evaluated per set (room beyond the cache).
  for (const Eigen::Index capacity :
       {Eigen::Index{40}, NearestNeighbourGp::kPrecomputedKernelRows + 1}) {
    NearestNeighbourGp gp(x, y, hyper(), 0.2, 30, NeighbourSearch::kExhaustive, capacity);
    LocalGpWorkspace w;
    const Eigen::Vector2d query = x.row(3).transpose() + Eigen::Vector2d(0.05, -0.02);
    gp.select(query, w);
    const std::uint64_t stamp = gp.stamp(3);
    gp.discount(3, 10.0, 100.0);
    gp.discount(7, 4.0, 100.0);
    gp.discount(7, 50.0, 100.0);  // capped at 100 sigma_n^2
    gp.discount(9, 0.5, 100.0);   // a factor below 1 changes nothing
    Eigen::VectorXd noise = Eigen::VectorXd::Constant(30, base);
    noise(3) = 10.0 * base;
    noise(7) = 100.0 * base;
    EXPECT_DOUBLE_EQ(gp.noiseVariance(3), noise(3));
    EXPECT_DOUBLE_EQ(gp.noiseVariance(7), noise(7));
    EXPECT_DOUBLE_EQ(gp.noiseVariance(9), base);
    EXPECT_EQ(gp.stamp(3), stamp);     // still as old as it was
    EXPECT_TRUE(gp.select(query, w));  // the workspace factorises again
    const auto [mean, variance] = heteroscedasticGp(x, y, noise, 0.2, query);
    EXPECT_NEAR(w.mean(query.data()), mean, 1e-9);
    EXPECT_NEAR(w.variance(query.data()), variance, 1e-9);
    // The discount moves with a row: row 7 removed, the last row takes its place at sigma_n^2.
    gp.remove(7);
    EXPECT_DOUBLE_EQ(gp.noiseVariance(7), base);
    EXPECT_DOUBLE_EQ(gp.noiseVariance(3), noise(3));
  }
}

TEST(OnlineLocalGp, AWorkspaceSeesAPointWrittenIntoItsSet) {
  const Eigen::MatrixXd x = randomInputs(40, 2);
  const Eigen::VectorXd y = targetsOf(x);
  NearestNeighbourGp gp(x, y, hyper(), 0.0, 10, NeighbourSearch::kExhaustive, 41);
  LocalGpWorkspace w;
  gp.reserve(w);
  const Eigen::Vector2d query(0.1, 0.2);
  gp.select(query, w);
  const double before = w.mean(query.data());
  EXPECT_FALSE(gp.select(query, w));  // nothing changed
  // The set's farthest point is replaced by the last (a new row number for it, the same
  // neighbours' indices may come back): the workspace must factorise again.
  const Eigen::Index farthest = w.rows.back();
  gp.insert(Eigen::Vector2d(query(0), query(1)).data(), 5.0);  // a point at the query
  gp.remove(farthest);
  EXPECT_TRUE(gp.select(query, w));
  EXPECT_GT(w.mean(query.data()), before + 1.0);  // pulled toward the new point's 5
}

OnlineGpSettings learning() {
  OnlineGpSettings s;
  s.enabled = true;
  s.max_points = 300;
  return s;
}

// The worst error of the GP's mean against plant(q, offset) at four points inside the data.
double worstError(const NearestNeighbourGp& gp, double offset) {
  LocalGpWorkspace w;
  double worst = 0.0;
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(0.1, 0.1), Eigen::Vector2d(-0.6, 0.4),
                                   Eigen::Vector2d(0.7, -0.7), Eigen::Vector2d(-0.3, -0.8)}) {
    worst = std::max(worst, std::abs(gp.mean(q, w) - plant(q, offset)));
  }
  return worst;
}

TEST(OnlineGp, KeepsASampleWhereTheGpIsUncertainAndDropsOneItExplains) {
  const Eigen::MatrixXd x = randomInputs(200, 3) * 0.5;  // inputs in [-1, 1]^2
  NearestNeighbourGp gp(x, targetsOf(x), hyper(), 0.0, 20, NeighbourSearch::kExhaustive,
                        onlineCapacity(200, learning()));
  OnlineGp online(gp, learning());
  const Eigen::Vector2d inside(0.2, -0.3), outside(1.9, 1.8);
  EXPECT_EQ(online.offer(inside.data(), plant(inside)), OnlineUpdate::kRejected);
  EXPECT_EQ(gp.size(), 200);
  EXPECT_EQ(online.offer(outside.data(), plant(outside)), OnlineUpdate::kAdded);
  EXPECT_EQ(gp.size(), 201);
  EXPECT_EQ(gp.target(200), plant(outside));
  const double nan = std::nan("");
  const Eigen::Vector2d bad(nan, 0.0);
  EXPECT_EQ(online.offer(bad.data(), 1.0), OnlineUpdate::kRejected);
  EXPECT_EQ(online.added(), 1);
}

TEST(OnlineGp, FollowsAPlantThatChangedByForgettingWhatItContradicts) {
  const Eigen::MatrixXd x = randomInputs(250, 4) * 0.5;
  NearestNeighbourGp gp(x, targetsOf(x), hyper(), 0.0, 20, NeighbourSearch::kExhaustive,
                        onlineCapacity(250, learning()));
  OnlineGp online(gp, learning());
  // The new plant is the old one plus 0.5 (ten sigma_n): samples of it, as driving gives.
  const Eigen::MatrixXd driven = randomInputs(600, 5) * 0.5;
  long replaced = 0;
  for (Eigen::Index i = 0; i < driven.rows(); ++i) {
    const Eigen::Vector2d p = driven.row(i).transpose();
    replaced += online.offer(p.data(), plant(p, 0.5)) == OnlineUpdate::kReplaced ? 1 : 0;
  }
  EXPECT_GT(replaced, 10);
  EXPECT_GT(online.forgotten(), 100);
  EXPECT_LT(worstError(gp, 0.5), 0.1);  // within two sigma_n of the new plant (0.5 from the old)
}

TEST(OnlineGp, ContradictedPointsBeyondTheForgetRadiusWeighLessButStay) {
  // Points along x every 0.2 lengthscales (l = 0.5: 0.1 apart) of an old plant that was 0
  // everywhere; a sample of a new plant, 0.5 (ten sigma_n) above it, at the middle.
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(41, 2);
  for (int i = 0; i < 41; ++i) x(i, 0) = -2.0 + 0.1 * i;
  OnlineGpSettings s = learning();
  NearestNeighbourGp gp(x, Eigen::VectorXd::Zero(41), hyper(), 0.0, 41,
                        NeighbourSearch::kExhaustive, onlineCapacity(41, s));
  OnlineGp online(gp, s);
  const Eigen::Vector2d middle(0.0, 0.0);
  ASSERT_EQ(online.offer(middle.data(), 0.5), OnlineUpdate::kReplaced);
  // Within 0.5 lengthscales (0.25 in x: 5 points) forgotten; from there to 1.5 (0.75 in x,
  // 10 more points) discounted; the rest untouched.
  EXPECT_EQ(online.forgotten(), 5);
  EXPECT_EQ(online.discounted(), 10);
  EXPECT_EQ(gp.size(), 41 - 5 + 1);
  const double base = hyper().noise_std * hyper().noise_std;
  int discounted = 0;
  for (Eigen::Index row = 0; row < gp.size(); ++row) {
    const double distance = std::abs(gp.input(row)(0)) / hyper().lengthscales(0);
    if (gp.noiseVariance(row) > base) {
      ++discounted;
      EXPECT_GT(distance, s.forget_radius);
      EXPECT_LE(distance, s.discount_radius + 1e-9);
      EXPECT_DOUBLE_EQ(gp.noiseVariance(row), s.discount_factor * base);
    }
  }
  EXPECT_EQ(discounted, 10);
}

/// What offering samples to a dictionary did.
struct Offered {
  long drifted = 0, replaced = 0;
  double rms = 0.0;  ///< the mean's RMS error over a grid inside the data, after
};

/// Offers `samples` inputs in [-1, 1]^2 of plant(x, offset) plus noise of `noise_std`
/// (seeded) to a dictionary of 250 points of plant(x) with the same noise, with the drift
/// rule (rate 0.05, the default bound) or without it.
Offered offerToOldPlant(int samples, double offset, double noise_std, bool drift) {
  OnlineGpSettings s = learning();
  s.drift_rate = drift ? 0.05 : 0.0;
  std::mt19937 random(9);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Eigen::MatrixXd x = randomInputs(250, 4) * 0.5;
  Eigen::VectorXd y = targetsOf(x);
  for (double& target : y) target += noise_std * noise(random);
  NearestNeighbourGp gp(x, y, hyper(), 0.0, 20, NeighbourSearch::kExhaustive,
                        onlineCapacity(250, s));
  OnlineGp online(gp, s);
  const Eigen::MatrixXd driven = randomInputs(samples, 5) * 0.5;
  Offered offered;
  for (Eigen::Index i = 0; i < driven.rows(); ++i) {
    const Eigen::Vector2d p = driven.row(i).transpose();
    const OnlineUpdate update =
        online.offer(p.data(), plant(p, offset) + noise_std * noise(random));
    offered.drifted += update == OnlineUpdate::kDrifted ? 1 : 0;
    offered.replaced += update == OnlineUpdate::kReplaced ? 1 : 0;
  }
  LocalGpWorkspace w;
  double sum = 0.0;
  for (int a = 0; a <= 20; ++a) {
    for (int b = 0; b <= 20; ++b) {
      const Eigen::Vector2d q(-0.9 + 0.09 * a, -0.9 + 0.09 * b);
      sum += std::pow(gp.mean(q, w) - plant(q, offset), 2);
    }
  }
  offered.rms = std::sqrt(sum / 441.0);
  return offered;
}

TEST(OnlineGp, FollowsABiasNoSampleContradictsByTheDriftOfTheErrorsNearItsPoints) {
  // The new plant is the old one plus 1.5 sigma_n: every sample is within two predictive
  // stds of the old points' mean, so none contradicts them, and where they are dense SoD's
  // rule finds nothing to add.
  const double bias = 1.5 * hyper().noise_std;
  const Offered without = offerToOldPlant(600, bias, 0.0, false);
  EXPECT_EQ(without.replaced, 0);
  EXPECT_EQ(without.drifted, 0);
  EXPECT_GT(without.rms, 0.8 * bias);  // the old plant's mean, nearly
  const Offered with = offerToOldPlant(600, bias, 0.0, true);
  EXPECT_EQ(with.replaced, 0);
  EXPECT_GT(with.drifted, 20);
  EXPECT_LT(with.rms, 0.5 * bias);
}

TEST(OnlineGp, TheNoiseOfAnUnchangedPlantSeldomDrifts) {
  // Samples of the same plant with noise of sigma_n: the running means seldom pass the
  // bound (a few in a hundred samples at most), and the GP ends no worse than without the
  // rule.
  const Offered without = offerToOldPlant(2000, 0.0, hyper().noise_std, false);
  const Offered with = offerToOldPlant(2000, 0.0, hyper().noise_std, true);
  EXPECT_LE(with.drifted, 2000 / 50);
  EXPECT_LT(with.rms, without.rms + 0.1 * hyper().noise_std);
}

TEST(OnlineGp, OnlyTheOfflinePointsAreRetiredForADrift) {
  // Offline points with x in [-2, -1] x [-2, 2]; samples with x in [1, 2] x [-2, 2], four
  // lengthscales (more than discount_radius) away, where the GP is unsure: they join by
  // SoD's rule. Then samples of the plant plus 1.5 sigma_n in both regions. The learnt points
  // hold the plant the kart drives, and only the offline ones, another plant's, may drift.
  OnlineGpSettings s = learning();
  s.drift_rate = 0.05;
  const auto in_region = [](Eigen::MatrixXd x, double side) {
    for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, 0) = side * (1.0 + 0.5 * std::abs(x(i, 0)));
    return x;
  };
  const Eigen::MatrixXd offline = in_region(randomInputs(250, 4), -1.0);
  NearestNeighbourGp gp(offline, targetsOf(offline), hyper(), 0.0, 20, NeighbourSearch::kExhaustive,
                        onlineCapacity(250, s));
  OnlineGp online(gp, s);
  const Eigen::MatrixXd learnt = in_region(randomInputs(400, 5), 1.0);
  for (Eigen::Index i = 0; i < learnt.rows(); ++i) {
    const Eigen::Vector2d p = learnt.row(i).transpose();
    online.offer(p.data(), plant(p));
  }
  ASSERT_GT(online.added(), 50);
  const double bias = 1.5 * hyper().noise_std;
  const auto drifts_of = [&](const Eigen::MatrixXd& x) {
    long drifted = 0;
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      const Eigen::Vector2d p = x.row(i).transpose();
      drifted += online.offer(p.data(), plant(p, bias)) == OnlineUpdate::kDrifted ? 1 : 0;
    }
    return drifted;
  };
  EXPECT_EQ(drifts_of(in_region(randomInputs(600, 6), 1.0)), 0);
  EXPECT_GT(drifts_of(in_region(randomInputs(600, 7), -1.0)), 20);
}

TEST(OnlineGp, AFullDictionaryForgetsTheOldestOfTheNewPointsNeighbours) {
  // 50 points along x, in the order they came; a new one past the right end.
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(50, 2);
  for (int i = 0; i < 50; ++i) x(i, 0) = -2.5 + 0.1 * i;
  OnlineGpSettings s = learning();
  s.max_points = 50;  // full from the start
  NearestNeighbourGp gp(x, targetsOf(x), hyper(), 0.0, 10, NeighbourSearch::kExhaustive,
                        onlineCapacity(50, s));
  OnlineGp online(gp, s);
  const Eigen::Vector2d far(4.0, 0.0);
  ASSERT_EQ(online.offer(far.data(), plant(far)), OnlineUpdate::kAdded);
  EXPECT_EQ(gp.size(), 50);
  // Its neighbours were rows 40-49: row 40 is gone (the last row moved into it), row 0, the
  // dictionary's oldest, stays; the new point is the last row.
  EXPECT_EQ(gp.input(0), x.row(0).transpose());
  EXPECT_EQ(gp.input(40), x.row(49).transpose());
  EXPECT_EQ(gp.input(49), far);
  EXPECT_EQ(online.forgotten(), 1);
}

TEST(OnlineGp, OfferingSamplesAllocatesNothing) {
  if (!test::countingAllocations()) GTEST_SKIP() << "no allocation counter under ASan";
  const Eigen::MatrixXd x = randomInputs(200, 7) * 0.5;
  NearestNeighbourGp gp(x, targetsOf(x), hyper(), 0.0, 20, NeighbourSearch::kExhaustive,
                        onlineCapacity(200, learning()));
  OnlineGp online(gp, learning());
  LocalGpWorkspace node;
  gp.reserve(node);
  const Eigen::MatrixXd driven = randomInputs(400, 8);
  const long before = test::heapAllocations();
  for (Eigen::Index i = 0; i < driven.rows(); ++i) {
    const Eigen::Vector2d p = driven.row(i).transpose();
    online.offer(p.data(), plant(p, 0.3));
    gp.select(p, node);
  }
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_GT(online.added(), 100);  // it grew and forgot
  EXPECT_GT(online.forgotten(), 50);
}

}  // namespace
}  // namespace kart
