// GP costs: training on 5000 samples (L-BFGS-B on 1000 of them, and the paper's mini-batch
// Adam on all), Subset of Data over 5000 candidates, and per OCP node the local GP's build
// (T_NN = 50, a new neighbour set) and its mean plus Jacobian (the set cached), against the
// nominal model's accelerations plus Jacobian as the baseline; one online sample offered to
// a dictionary that learns.

#include <benchmark/benchmark.h>

#include <random>

#include "models/gaussian_process.h"
#include "models/local_gp.h"
#include "models/nominal_model.h"
#include "models/online_gp.h"

namespace {

struct Data {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
};

/// 5000 samples over the GP's six inputs, in kart-like ranges, with a smooth target.
Data kartLikeData(int n = 5000) {
  std::mt19937 random(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Data d{Eigen::MatrixXd(n, 6), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    d.x.row(i) << 7.0 + 4.0 * u(random), 0.5 * u(random), u(random), 2.0 * u(random),
        0.3 * u(random), u(random);
    d.y(i) = 20.0 * d.x(i, 4) - d.x(i, 0) * d.x(i, 2) + 0.2 * u(random);
  }
  return d;
}

kart::SeArdHyperparameters typicalHyper() {
  Eigen::VectorXd l(6);
  l << 3.0, 0.4, 0.8, 2.0, 0.15, 1.0;
  return {l, 4.0, 0.2};
}

void BM_TrainLbfgsb5000(benchmark::State& state) {
  const Data d = kartLikeData();
  for (auto _ : state) benchmark::DoNotOptimize(kart::trainGaussianProcess(d.x, d.y).hyper);
}
BENCHMARK(BM_TrainLbfgsb5000)->Unit(benchmark::kSecond)->Iterations(1);

void BM_TrainMiniBatch5000(benchmark::State& state) {
  const Data d = kartLikeData();
  kart::GpTrainingSettings settings;
  settings.optimiser = kart::GpOptimiser::kMinibatch;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kart::trainGaussianProcess(d.x, d.y, settings).hyper);
  }
}
BENCHMARK(BM_TrainMiniBatch5000)->Unit(benchmark::kSecond)->Iterations(1);

void BM_SubsetOfData5000(benchmark::State& state) {
  const Data d = kartLikeData();
  std::size_t kept = 0;
  for (auto _ : state) kept = kart::selectSubsetOfData(d.x, typicalHyper(), 1.0).size();
  state.counters["kept"] = static_cast<double>(kept);
}
BENCHMARK(BM_SubsetOfData5000)->Unit(benchmark::kMillisecond);

/// A SoD-sized set (800 points) for the local GPs.
const Data& sodSet() {
  static const Data d = kartLikeData(800);
  return d;
}

void BM_LocalGpBuildT50(benchmark::State& state) {
  const kart::NearestNeighbourGp gp(sodSet().x, sodSet().y, typicalHyper(), 0.0, 50);
  kart::LocalGpWorkspace workspace;
  int i = 0;
  for (auto _ : state) {
    // Alternate between two far-apart queries: every call finds a new set.
    benchmark::DoNotOptimize(gp.mean(sodSet().x.row((i++ % 2) * 400).transpose(), workspace));
  }
}
BENCHMARK(BM_LocalGpBuildT50)->Unit(benchmark::kMicrosecond);

/// A new neighbour set (search, gather, factorisation) of T_NN 50 among `rows` points, by
/// the k-d tree (search 0) or exhaustively (1): where NeighbourSearch::kAuto switches.
void BM_LocalGpSelectT50(benchmark::State& state) {
  const Data d = kartLikeData(static_cast<int>(state.range(0)));
  const auto search =
      state.range(1) != 0 ? kart::NeighbourSearch::kExhaustive : kart::NeighbourSearch::kTree;
  const kart::NearestNeighbourGp gp(d.x, d.y, typicalHyper(), 0.0, 50, search);
  kart::LocalGpWorkspace workspace;
  const Eigen::Index far = d.x.rows() / 2;
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(gp.select(d.x.row((i++ % 2) * far).transpose(), workspace));
  }
}
BENCHMARK(BM_LocalGpSelectT50)
    ->ArgNames({"rows", "exhaustive"})
    ->ArgsProduct({{250, 500, 1000, 2000, 4000}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

void BM_LocalGpMeanJacobianT50(benchmark::State& state) {
  const kart::NearestNeighbourGp gp(sodSet().x, sodSet().y, typicalHyper(), 0.0, 50);
  kart::LocalGpWorkspace workspace;
  const Eigen::VectorXd x = sodSet().x.row(10).transpose();
  Eigen::VectorXd gradient;
  for (auto _ : state) benchmark::DoNotOptimize(gp.mean(x, workspace, &gradient));
}
BENCHMARK(BM_LocalGpMeanJacobianT50)->Unit(benchmark::kMicrosecond);

/// The selected local GP's mean and gradient alone, as the shooting calls it at every RK4
/// stage (the neighbour search is once per solve): T_NN 50 neighbours.
void BM_LocalGpWorkspaceMeanT50(benchmark::State& state) {
  const kart::NearestNeighbourGp gp(sodSet().x, sodSet().y, typicalHyper(), 0.0, 50);
  kart::LocalGpWorkspace workspace;
  const Eigen::VectorXd x = sodSet().x.row(10).transpose();
  gp.select(x, workspace);
  double gradient[6];
  for (auto _ : state) {
    benchmark::DoNotOptimize(workspace.mean(x.data(), gradient));
    benchmark::DoNotOptimize(gradient[0]);
  }
}
BENCHMARK(BM_LocalGpWorkspaceMeanT50)->Unit(benchmark::kMicrosecond);

/// One online sample offered to a dictionary of `rows` points (T_NN 50, room for 500 more):
/// the local GP at the sample, SoD's rule, and where the sample contradicts the points near
/// it (a target shifted by five sigma_n, every second sample) their forgetting and its
/// insertion.
void BM_OnlineGpOffer(benchmark::State& state) {
  const Data d = kartLikeData(static_cast<int>(state.range(0)));
  const Data driven = kartLikeData(4000);
  kart::OnlineGpSettings settings;
  settings.enabled = true;
  settings.max_points = static_cast<int>(state.range(0)) + 500;
  kart::NearestNeighbourGp gp(d.x, d.y, typicalHyper(), 0.0, 50, kart::NeighbourSearch::kExhaustive,
                              kart::onlineCapacity(d.x.rows(), settings));
  kart::OnlineGp online(gp, settings);
  long i = 0;
  for (auto _ : state) {
    const Eigen::Index k = i % driven.x.rows();
    const Eigen::Matrix<double, 6, 1> x = driven.x.row(k).transpose();
    benchmark::DoNotOptimize(online.offer(x.data(), driven.y(k) + (i % 2 == 0 ? 1.0 : 0.0)));
    ++i;
  }
  state.counters["added"] = static_cast<double>(online.added());
  state.counters["forgotten"] = static_cast<double>(online.forgotten());
}
BENCHMARK(BM_OnlineGpOffer)->ArgName("rows")->Arg(500)->Arg(1500)->Unit(benchmark::kMicrosecond);

void BM_NominalModelJacobian(benchmark::State& state) {
  const kart::NominalModel model{kart::KartParams{}};
  kart::AccelerationInput x;
  x << 7.0, 0.1, 0.5, 1.0, 0.1, 0.2;
  kart::AccelerationJacobian jacobian;
  for (auto _ : state) benchmark::DoNotOptimize(model.evaluate(x, &jacobian));
}
BENCHMARK(BM_NominalModelJacobian)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
