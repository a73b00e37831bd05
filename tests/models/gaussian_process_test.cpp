// The SE-ARD GP: posterior against a dense solve, the mean's Jacobian and the likelihood's
// gradient against finite differences, and training that recovers a known GP.

#include "models/gaussian_process.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "common/finite_difference.h"
#include "tests/test_util/numeric_assertions.h"

namespace kart {
namespace {

Eigen::MatrixXd randomInputs(int n, int d, unsigned seed, double scale = 1.0) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-scale, scale);
  Eigen::MatrixXd x(n, d);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) x(i, j) = uniform(random);
  }
  return x;
}

SeArdHyperparameters hyper(std::initializer_list<double> lengthscales, double s, double n) {
  Eigen::VectorXd l(static_cast<Eigen::Index>(lengthscales.size()));
  int i = 0;
  for (const double value : lengthscales) l(i++) = value;
  return {l, s, n};
}

TEST(GaussianProcess, PosteriorMeanAndVarianceEqualADenseSolve) {
  const Eigen::MatrixXd x = randomInputs(40, 3, 1);
  Eigen::VectorXd y(40);
  for (int i = 0; i < 40; ++i) y(i) = std::sin(2.0 * x(i, 0)) + x(i, 1) * x(i, 2) + 0.3;
  const SeArdHyperparameters h = hyper({0.7, 1.1, 0.9}, 1.3, 0.2);
  const GaussianProcess gp(x, y, h, 0.3);
  Eigen::MatrixXd k(40, 40);
  for (int a = 0; a < 40; ++a) {
    for (int b = 0; b < 40; ++b) k(a, b) = seArdKernel(x.row(a), x.row(b), h);
  }
  const Eigen::MatrixXd k_noisy = k + h.noise_std * h.noise_std * Eigen::MatrixXd::Identity(40, 40);
  const Eigen::VectorXd alpha = k_noisy.fullPivLu().solve((y.array() - 0.3).matrix());
  EXPECT_TRUE(test::compareMatrices(gp.alpha(), alpha, 1e-8));
  const Eigen::VectorXd query = Eigen::Vector3d(0.2, -0.4, 0.5);
  Eigen::VectorXd k_star(40);
  for (int a = 0; a < 40; ++a) k_star(a) = seArdKernel(query, x.row(a), h);
  EXPECT_NEAR(gp.mean(query), 0.3 + k_star.dot(alpha), 1e-8);
  EXPECT_NEAR(gp.variance(query),
              h.signal_std * h.signal_std - k_star.dot(k_noisy.fullPivLu().solve(k_star)), 1e-8);
  // Far from the data: the prior.
  const Eigen::VectorXd far = Eigen::Vector3d(50.0, 50.0, 50.0);
  EXPECT_NEAR(gp.mean(far), 0.3, 1e-12);
  EXPECT_NEAR(gp.variance(far), h.signal_std * h.signal_std, 1e-12);
}

TEST(GaussianProcess, MeanJacobianMatchesFiniteDifferences) {
  const Eigen::MatrixXd x = randomInputs(30, 6, 2);
  Eigen::VectorXd y = x.col(0).array().sin() + x.col(3).array() * x.col(5).array();
  const GaussianProcess gp(x, y, hyper({0.8, 1.0, 1.2, 0.6, 2.0, 0.9}, 1.0, 0.1), 0.0);
  const Eigen::VectorXd query = (Eigen::VectorXd(6) << 0.1, 0.2, -0.3, 0.4, -0.5, 0.6).finished();
  Eigen::VectorXd gradient;
  gp.mean(query, &gradient);
  const Eigen::MatrixXd numeric = centralDifferenceJacobian(
      [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
        return Eigen::VectorXd::Constant(1, gp.mean(z));
      },
      query);
  EXPECT_TRUE(
      test::compareMatrices(gradient.transpose(), numeric, test::kFiniteDifferenceTolerance));
}

TEST(LogMarginalLikelihood, GradientMatchesFiniteDifferences) {
  const Eigen::MatrixXd x = randomInputs(50, 3, 3);
  Eigen::VectorXd y = (2.0 * x.col(0)).array().sin() + 0.5 * x.col(2).array();
  const Eigen::VectorXd theta = logHyperparameters(hyper({0.6, 1.4, 0.9}, 0.8, 0.3));
  Eigen::VectorXd gradient;
  logMarginalLikelihood(x, y, theta, &gradient);
  const Eigen::MatrixXd numeric = centralDifferenceJacobian(
      [&](const Eigen::VectorXd& t) -> Eigen::VectorXd {
        return Eigen::VectorXd::Constant(1, logMarginalLikelihood(x, y, t));
      },
      theta);
  EXPECT_TRUE(test::compareMatrices(gradient.transpose(), numeric, 1e-5));
}

/// 500 points drawn from a GP with lengthscales (0.5, 2.0), signal 1.5, noise 0.1.
struct KnownGp {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
};

KnownGp knownGp() {
  const int n = 500;
  KnownGp data{randomInputs(n, 2, 4, 2.0), Eigen::VectorXd(n)};
  const SeArdHyperparameters truth = hyper({0.5, 2.0}, 1.5, 0.1);
  Eigen::MatrixXd k(n, n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) k(a, b) = seArdKernel(data.x.row(a), data.x.row(b), truth);
  }
  k.diagonal().array() += 1e-8;
  std::mt19937 random(5);
  std::normal_distribution<double> normal;
  Eigen::VectorXd white(n), noise(n);
  for (int i = 0; i < n; ++i) white(i) = normal(random), noise(i) = 0.1 * normal(random);
  data.y = Eigen::LLT<Eigen::MatrixXd>(k).matrixL() * white + noise;
  return data;
}

TEST(TrainGaussianProcess, RecoversTheLengthscalesOfAKnownGp) {
  const KnownGp data = knownGp();
  GpTrainingSettings settings;
  settings.min_noise_std = 0.01;
  settings.max_points = 500;
  const GpTrainingResult result = trainGaussianProcess(data.x, data.y, settings);
  EXPECT_NEAR(result.hyper.lengthscales(0) / 0.5, 1.0, 0.2);
  EXPECT_NEAR(result.hyper.lengthscales(1) / 2.0, 1.0, 0.2);
  EXPECT_NEAR(result.hyper.noise_std / 0.1, 1.0, 0.3);
  EXPECT_GT(result.iterations, 0);
}

TEST(TrainGaussianProcess, PapersMiniBatchOptimiserGetsCloseToo) {
  const KnownGp data = knownGp();
  GpTrainingSettings settings;
  settings.min_noise_std = 0.01;
  settings.optimiser = GpOptimiser::kMinibatch;
  settings.epochs = 150;
  settings.learning_rate = 0.02;  // fewer epochs than the paper's 400 at 0.001
  const GpTrainingResult result = trainGaussianProcess(data.x, data.y, settings);
  EXPECT_EQ(result.iterations, 150 * 5);
  EXPECT_NEAR(result.hyper.lengthscales(0) / 0.5, 1.0, 0.3);
  EXPECT_NEAR(result.hyper.lengthscales(1) / 2.0, 1.0, 0.3);
}

TEST(TrainGaussianProcess, KeepsTheNoiseFloorInPhysicalUnits) {
  const Eigen::MatrixXd x = randomInputs(200, 2, 6);
  const Eigen::VectorXd y = 10.0 * x.col(0);  // noise-free, large scale
  const GpTrainingResult result = trainGaussianProcess(x, y, GpTrainingSettings{});
  EXPECT_GE(result.hyper.noise_std, 0.15 * (1.0 - 1e-9));
  EXPECT_LT(result.hyper.noise_std, 0.5);
}

TEST(SubsetOfData, ThresholdZeroKeepsAllAndAHugeOneKeepsOne) {
  const Eigen::MatrixXd x = randomInputs(60, 3, 7);
  const SeArdHyperparameters h = hyper({0.5, 0.5, 0.5}, 1.0, 0.2);
  EXPECT_EQ(selectSubsetOfData(x, h, 0.0).size(), 60u);
  const std::vector<int> one = selectSubsetOfData(x, h, 1e9);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], 0);
}

TEST(SubsetOfData, EveryPointLeftOutIsExplainedByThoseKept) {
  const Eigen::MatrixXd x = randomInputs(400, 2, 8);
  const SeArdHyperparameters h = hyper({0.6, 0.6}, 1.0, 0.2);
  const double threshold = 1.0;
  const std::vector<int> kept = selectSubsetOfData(x, h, threshold);
  EXPECT_GT(kept.size(), 5u);
  EXPECT_LT(kept.size(), 200u);  // a dense cloud: most points are redundant
  // Against a direct computation on the final subset: every point's latent variance is at
  // most the threshold (adding points only lowers it).
  Eigen::MatrixXd xs(static_cast<Eigen::Index>(kept.size()), 2);
  for (std::size_t i = 0; i < kept.size(); ++i)
    xs.row(static_cast<Eigen::Index>(i)) = x.row(kept[i]);
  const GaussianProcess gp(xs, Eigen::VectorXd::Zero(xs.rows()), h, 0.0);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    if (std::find(kept.begin(), kept.end(), static_cast<int>(i)) != kept.end()) continue;
    EXPECT_LE(gp.variance(x.row(i).transpose()), threshold * h.noise_std * h.noise_std + 1e-9)
        << "point " << i;
  }
}

}  // namespace
}  // namespace kart
