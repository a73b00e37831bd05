// Ipopt solve times of the nominal NMPC: per control step over one closed-loop lap of
// indoor180 (the baseline of the real-time issue), and one cold vs one warm solve.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "controller/ipopt_solver.h"
#include "experiments/race.h"
#include "models/nominal_model.h"
#include "tracks/min_curvature.h"

namespace {

const std::string kTrack = std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv";

double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

void BM_IpoptSolveTimesOverALap(benchmark::State& state) {
  const kart::Track track = kart::loadTrack(kTrack);
  std::vector<double> ms;
  int iterations = 0, rescued_or_slow = 0;
  for (auto _ : state) {
    const kart::experiments::RaceOutcome outcome =
        kart::experiments::runRace(track, kart::KartParams{}, {}, 1, "");
    for (const kart::experiments::RaceLogRow& row : outcome.log) {
      if (row.solve_status.empty()) continue;
      ms.push_back(row.solve_ms);
      iterations += row.iterations;
      if (row.iterations > 30) ++rescued_or_slow;
    }
    state.counters["laps"] = static_cast<double>(outcome.lap_times_s.size());
  }
  state.counters["solves"] = static_cast<double>(ms.size());
  double mean = 0.0;
  for (const double m : ms) mean += m / static_cast<double>(ms.size());
  state.counters["mean_ms"] = mean;
  state.counters["p50_ms"] = percentile(ms, 0.5);
  state.counters["p99_ms"] = percentile(ms, 0.99);
  state.counters["max_ms"] = percentile(ms, 1.0);
  state.counters["mean_iterations"] =
      static_cast<double>(iterations) / static_cast<double>(ms.size());
  state.counters["over_30_iterations"] = rescued_or_slow;
}
BENCHMARK(BM_IpoptSolveTimesOverALap)->Iterations(1)->Unit(benchmark::kSecond);

/// One solve entering the first U-turn of indoor180 at 8 m/s, cold or warm (from the
/// solution of the same problem 0.4 m earlier, shifted).
void solveEnteringATurn(benchmark::State& state, bool warm) {
  const kart::Track track = kart::loadTrack(kTrack);
  const kart::MinCurvatureResult line = kart::computeMinCurvatureLine(track, {});
  const kart::KartParams params;
  const kart::NominalModel model(params);
  const kart::SpatialDynamics dynamics(model, track);
  const kart::Ocp ocp(kart::OcpSettings{}, dynamics, line.line, params);
  kart::IpoptOcpSolver solver;
  kart::StateVector x0 = kart::StateVector::Zero();
  x0(kart::kVx) = 8.0;
  const double s0 = 20.0;
  const kart::SolveResult first = solver.solve(ocp, s0 - 0.4, x0, nullptr);
  const kart::OcpSolution shifted = kart::shiftedSolution(ocp, first.solution, 0.4);
  int iterations = 0;
  for (auto _ : state) {
    const kart::SolveResult result = solver.solve(ocp, s0, x0, warm ? &shifted : nullptr);
    iterations = result.iterations;
    benchmark::DoNotOptimize(result.cost);
  }
  state.counters["iterations"] = iterations;
}

void BM_IpoptColdSolve(benchmark::State& state) { solveEnteringATurn(state, false); }
void BM_IpoptWarmSolve(benchmark::State& state) { solveEnteringATurn(state, true); }
BENCHMARK(BM_IpoptColdSolve)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IpoptWarmSolve)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
