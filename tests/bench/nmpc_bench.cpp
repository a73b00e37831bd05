// Ipopt solve times of the nominal NMPC: per control step over one closed-loop lap of
// indoor180 (the baseline of the real-time issue), and one cold vs one warm solve.

#include <benchmark/benchmark.h>

#include <string>

#include "controller/ipopt_solver.h"
#include "experiments/race.h"
#include "models/nominal_model.h"
#include "tracks/min_curvature.h"

namespace {

const std::string kTrack = std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv";

void BM_IpoptSolveTimesOverALap(benchmark::State& state) {
  const kart::Track track = kart::loadTrack(kTrack);
  const kart::experiments::RaceConfig config;
  kart::experiments::SolveTimeStatistics times;
  for (auto _ : state) {
    const kart::experiments::RaceOutcome outcome =
        kart::experiments::runRace(track, kart::KartParams{}, config, 1, "");
    times = kart::experiments::solveTimeStatistics(outcome.log, config.nmpc.control_period_s);
    state.counters["laps"] = static_cast<double>(outcome.lap_times_s.size());
  }
  state.counters["solves"] = times.solves;
  state.counters["mean_ms"] = times.mean;
  state.counters["p50_ms"] = times.p50;
  state.counters["p99_ms"] = times.p99;
  state.counters["max_ms"] = times.max;
  state.counters["deadline_misses"] = times.deadline_misses;
  state.counters["mean_iterations"] = times.mean_iterations;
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
