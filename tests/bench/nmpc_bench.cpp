// The NMPC's solvers side by side: Ipopt (the baseline) and the RTI SQP, per control step
// over one closed-loop lap of indoor180, and one warm step entering a turn with either
// model (nominal, GP in nn mode with its neighbour update); one cold vs one warm Ipopt
// solve; and the pieces of a step: one shooting pass over the horizon with sensitivities
// (what every iteration pays), the GP's neighbour update, the RTI's preparation and
// feedback phases.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "controller/gp_interval_models.h"
#include "controller/ipopt_solver.h"
#include "controller/rti_solver.h"
#include "experiments/race.h"
#include "models/nominal_model.h"
#include "tracks/min_curvature.h"

namespace {

const std::string kTrack = std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv";

/// Solve-time statistics of the NMPC over one closed-loop lap with `solver`: the nominal
/// model, or with `gp` the LbNMPC on the shipped GP model (the defaults: the cautious
/// LbNMPC), with `adjust` applied to the race config. The plant is charged the measured
/// read-to-send time (the feedback phase: latency_*), and the full step (solve_ms: both
/// phases) is beside it.
void solveTimesOverALap(benchmark::State& state, kart::OcpSolverKind solver, bool gp = false,
                        const std::function<void(kart::experiments::RaceConfig&)>& adjust = {}) {
  const kart::Track track = kart::loadTrack(kTrack);
  kart::experiments::RaceConfig config;
  config.solver = solver;
  config.latency.mode = kart::experiments::LatencyMode::kMeasured;
  if (gp) {
    config.controller = kart::ControllerKind::kGp;
    config.gp_model = std::string(KART_SOURCE_DIR) + "/models/gp/indoor180.json";
  }
  if (adjust) adjust(config);
  kart::experiments::SolveTimeStatistics times, driving;
  std::vector<kart::experiments::RaceLogRow> after_launch_log;
  for (auto _ : state) {
    const kart::experiments::RaceOutcome outcome =
        kart::experiments::runRace(track, kart::KartParams{}, config, 1, "");
    times = kart::experiments::solveTimeStatistics(outcome.log, config.nmpc.control_period_s);
    // The same over the steps the NMPC drove (not the launch's warm-up solves).
    std::vector<kart::experiments::RaceLogRow> after_launch;
    for (const kart::experiments::RaceLogRow& row : outcome.log) {
      if (row.source != kart::CommandSource::kLaunch) after_launch.push_back(row);
    }
    driving = kart::experiments::solveTimeStatistics(after_launch, config.nmpc.control_period_s);
    after_launch_log = after_launch;
    state.counters["laps"] = static_cast<double>(outcome.lap_times_s.size());
    state.counters["rescues"] = outcome.rescues;
  }
  state.counters["driving_mean_ms"] = driving.mean;
  state.counters["driving_max_ms"] = driving.max;
  state.counters["solves"] = times.solves;
  state.counters["mean_ms"] = times.mean;
  state.counters["p50_ms"] = times.p50;
  state.counters["p99_ms"] = times.p99;
  state.counters["max_ms"] = times.max;
  state.counters["warm_max_ms"] = times.warm_max;
  state.counters["feedback_mean_ms"] = times.feedback_mean;
  state.counters["latency_mean_ms"] = driving.latency_mean;
  state.counters["latency_p99_ms"] = driving.latency_p99;
  state.counters["latency_max_ms"] = driving.latency_max;
  state.counters["deadline_misses"] = times.deadline_misses;
  state.counters["mean_iterations"] = times.mean_iterations;
  double learn_mean = 0.0, learn_max = 0.0;  // of the online learning (0 without it)
  for (const kart::experiments::RaceLogRow& row : after_launch_log) {
    learn_mean += row.learn_ms / static_cast<double>(after_launch_log.size());
    learn_max = std::max(learn_max, row.learn_ms);
  }
  state.counters["learn_mean_ms"] = learn_mean;
  state.counters["learn_max_ms"] = learn_max;
}
void BM_IpoptSolveTimesOverALap(benchmark::State& state) {
  solveTimesOverALap(state, kart::OcpSolverKind::kIpopt);
}
void BM_RtiSolveTimesOverALap(benchmark::State& state) {
  solveTimesOverALap(state, kart::OcpSolverKind::kRti);
}
void BM_IpoptGpSolveTimesOverALap(benchmark::State& state) {
  solveTimesOverALap(state, kart::OcpSolverKind::kIpopt, true);
}
void BM_RtiGpSolveTimesOverALap(benchmark::State& state) {
  solveTimesOverALap(state, kart::OcpSolverKind::kRti, true);
}
/// The defect tolerance `tolerance` for both models (0: every second QP solved; the
/// defaults skip some for the nominal model only).
std::function<void(kart::experiments::RaceConfig&)> defectTolerance(double tolerance) {
  return [tolerance](kart::experiments::RaceConfig& config) {
    config.rti.defect_tolerance = tolerance;
    config.rti.interval_model_defect_tolerance = tolerance;
  };
}
void BM_RtiEveryQpSolveTimesOverALap(benchmark::State& state) {
  solveTimesOverALap(state, kart::OcpSolverKind::kRti, false, defectTolerance(0.0));
}
void BM_RtiGpSkippingSolveTimesOverALap(benchmark::State& state) {
  solveTimesOverALap(state, kart::OcpSolverKind::kRti, true,
                     defectTolerance(kart::RtiSolverSettings{}.defect_tolerance));
}
/// The paper's plain LbNMPC formulation: no uncertainty penalty.
void BM_RtiGpPlainSolveTimesOverALap(benchmark::State& state) {
  solveTimesOverALap(
      state, kart::OcpSolverKind::kRti, true,
      [](kart::experiments::RaceConfig& config) { config.gp.cautious.weight = 0.0; });
}
/// The LbNMPC learning while it drives (gp.online), on the default plant and on a plant whose
/// tyres lose grip 10 s into the lap (the large mismatch's peaks).
void BM_RtiGpAdaptiveSolveTimesOverALap(benchmark::State& state) {
  solveTimesOverALap(
      state, kart::OcpSolverKind::kRti, true,
      [](kart::experiments::RaceConfig& config) { config.gp.online.enabled = true; });
}
/// The plant loses grip 10 s into the lap; `discount`: contradicted points beyond the forget
/// radius are discounted (the default) or left as they are (the baseline of its cost).
void adaptiveSwitch(benchmark::State& state, bool discount) {
  solveTimesOverALap(state, kart::OcpSolverKind::kRti, true,
                     [discount](kart::experiments::RaceConfig& config) {
                       config.gp.online.enabled = true;
                       if (!discount) config.gp.online.discount_radius = 0.0;
                       kart::sim::MismatchPhase worn;
                       worn.from_s = 10.0;
                       worn.mismatch.tyre_front_peak_scale = 0.85;
                       worn.mismatch.tyre_rear_peak_scale = 0.85;
                       config.sim.mismatch_schedule.push_back(worn);
                     });
}
void BM_RtiGpAdaptiveSwitchSolveTimesOverALap(benchmark::State& state) {
  adaptiveSwitch(state, true);
}
void BM_RtiGpAdaptiveSwitchNoDiscountSolveTimesOverALap(benchmark::State& state) {
  adaptiveSwitch(state, false);
}
BENCHMARK(BM_RtiGpAdaptiveSolveTimesOverALap)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_RtiGpAdaptiveSwitchSolveTimesOverALap)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_RtiGpAdaptiveSwitchNoDiscountSolveTimesOverALap)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK(BM_IpoptSolveTimesOverALap)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_RtiSolveTimesOverALap)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_IpoptGpSolveTimesOverALap)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_RtiGpSolveTimesOverALap)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_RtiEveryQpSolveTimesOverALap)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_RtiGpSkippingSolveTimesOverALap)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_RtiGpPlainSolveTimesOverALap)->Iterations(1)->Unit(benchmark::kSecond);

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

/// The nominal OCP and the GP OCP (the shipped model, nn mode) of indoor180, and a plan
/// entering the first U-turn to evaluate them along.
struct BothOcps {
  explicit BothOcps(const kart::OcpSettings& settings = {})
      : track(kart::loadTrack(kTrack)),
        line(kart::computeMinCurvatureLine(track, {}).line),
        nominal(params),
        nominal_dynamics(nominal, track),
        nominal_ocp(settings, nominal_dynamics, line, params),
        gp_file(kart::loadGpModel(std::string(KART_SOURCE_DIR) + "/models/gp/indoor180.json")),
        sod(gp_file),
        gp_dynamics(sod, track),
        nodes(gp_file, kart::GpControllerSettings{}),
        gp_ocp(settings, gp_dynamics, line, params, kart::OcpOptions{.interval_models = &nodes}),
        nominal_data(nominal_ocp.createData()),
        gp_data(gp_ocp.createData()) {
    kart::StateVector x0 = kart::StateVector::Zero();
    x0(kart::kVx) = 8.0;
    kart::IpoptOcpSolver solver;
    plan = solver.solve(nominal_ocp, s0, x0, nullptr).solution.primal;
    nominal_ocp.prepare(nominal_data, plan);
    gp_ocp.prepare(gp_data, plan);
  }
  /// One pass over every interval with sensitivities; returns a checksum.
  static double shootingPass(const kart::Ocp& ocp, const kart::OcpData& data,
                             const kart::OcpTrajectory& plan, double s0) {
    double sum = 0.0;
    kart::StateJacobian a;
    kart::InputJacobian b;
    for (int j = 0; j < ocp.intervals(); ++j) {
      sum += ocp.shoot(data, s0, j, plan.x[j], plan.u[j], &a, &b).sum() + a(0, 0) + b(0, 0);
    }
    return sum;
  }
  kart::KartParams params;
  kart::Track track;
  kart::ReferenceLine line;
  kart::NominalModel nominal;
  kart::SpatialDynamics nominal_dynamics;
  kart::Ocp nominal_ocp;
  kart::GpModelFile gp_file;
  kart::SodGpModel sod;
  kart::SpatialDynamics gp_dynamics;
  kart::GpIntervalModels nodes;
  kart::Ocp gp_ocp;
  kart::OcpData nominal_data, gp_data;  ///< both prepared at the plan
  kart::OcpTrajectory plan;
  double s0 = 20.0;
};

void BM_ShootingPassNominal(benchmark::State& state) {
  const BothOcps f;
  for (auto _ : state)
    benchmark::DoNotOptimize(BothOcps::shootingPass(f.nominal_ocp, f.nominal_data, f.plan, f.s0));
}
void BM_ShootingPassGpNearestNeighbour(benchmark::State& state) {
  const BothOcps f;
  for (auto _ : state)
    benchmark::DoNotOptimize(BothOcps::shootingPass(f.gp_ocp, f.gp_data, f.plan, f.s0));
}
BENCHMARK(BM_ShootingPassNominal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShootingPassGpNearestNeighbour)->Unit(benchmark::kMillisecond);

/// The NN update of one control step: every node's sets re-selected along a plan moved on
/// by 0.5 m (alternating with the unshifted plan, so the sets change every call).
void BM_GpNeighbourUpdate(benchmark::State& state) {
  BothOcps f;
  kart::OcpSolution previous;
  previous.primal = f.plan;
  const kart::OcpTrajectory moved = kart::shiftedSolution(f.gp_ocp, previous, 0.5).primal;
  const std::unique_ptr<kart::GpIntervalModelsData> nodes =
      f.nodes.createNodes(f.gp_ocp.intervals());
  f.nodes.prepare(f.plan, *nodes);
  const long before = nodes->factorisations();
  bool flip = false;
  for (auto _ : state) {
    f.nodes.prepare(flip ? f.plan : moved, *nodes);
    flip = !flip;
  }
  state.counters["factorisations_per_update"] = benchmark::Counter(
      static_cast<double>(nodes->factorisations() - before), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_GpNeighbourUpdate)->Unit(benchmark::kMicrosecond);

/// One warm control step entering the turn with either model and either solver: the
/// OCP's preparation (steps to speed, the GP's neighbour update) and the solve, from the plan
/// 0.4 m earlier shifted; alternating with the unshifted plan for the GP, so that its
/// neighbour sets change every call as they do in a race.
void warmStep(benchmark::State& state, bool gp, kart::OcpSolver& solver, bool adaptive_steps) {
  kart::OcpSettings settings;  // adaptive steps by default
  if (!adaptive_steps) settings.rk4_step_per_speed_squared = 0.0;
  BothOcps f(settings);
  const kart::Ocp& ocp = gp ? f.gp_ocp : f.nominal_ocp;
  kart::OcpData& data = gp ? f.gp_data : f.nominal_data;
  kart::StateVector x0 = f.plan.x[0];
  kart::OcpSolution previous;
  previous.primal = f.plan;
  const kart::OcpSolution moved = kart::shiftedSolution(ocp, previous, 0.4);
  kart::IpoptOcpSolver reference;  // a warm start with duals for Ipopt
  const kart::SolveResult first = reference.solve(ocp, data, f.s0, x0, nullptr);
  const kart::OcpSolution warm = kart::shiftedSolution(ocp, first.solution, 0.4);
  bool flip = false;
  int iterations = 0;
  for (auto _ : state) {
    ocp.prepare(data, flip ? f.plan : moved.primal);  // steps to speed, the GP's neighbours
    flip = !flip;
    const kart::SolveResult result = solver.solve(ocp, data, f.s0 + 0.4, x0, &warm);
    iterations = result.iterations;
    benchmark::DoNotOptimize(result.cost);
  }
  state.counters["iterations"] = iterations;
}
/// With the defaults: the speed-adaptive RK4 steps, two QPs a step (three with the GP).
void BM_IpoptWarmStepNominal(benchmark::State& state) {
  kart::IpoptOcpSolver solver;
  warmStep(state, false, solver, true);
}
void BM_RtiWarmStepNominal(benchmark::State& state) {
  kart::RtiOcpSolver solver;
  warmStep(state, false, solver, true);
}
void BM_IpoptWarmStepGp(benchmark::State& state) {
  kart::IpoptOcpSolver solver;
  warmStep(state, true, solver, true);
}
void BM_RtiWarmStepGp(benchmark::State& state) {
  kart::RtiOcpSolver solver;
  warmStep(state, true, solver, true);
}
/// The textbook real-time iteration: one QP a step.
void BM_RtiWarmStepNominalOneQp(benchmark::State& state) {
  kart::RtiSolverSettings settings;
  settings.iterations = 1;
  kart::RtiOcpSolver solver(settings);
  warmStep(state, false, solver, true);
}
/// The fixed RK4 steps (rk4_step_m everywhere, ocp.rk4_step_per_speed_squared = 0).
void BM_RtiWarmStepNominalFixedSteps(benchmark::State& state) {
  kart::RtiOcpSolver solver;
  warmStep(state, false, solver, false);
}
void BM_RtiWarmStepGpFixedSteps(benchmark::State& state) {
  kart::RtiOcpSolver solver;
  warmStep(state, true, solver, false);
}
BENCHMARK(BM_IpoptWarmStepNominal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RtiWarmStepNominal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IpoptWarmStepGp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RtiWarmStepGp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RtiWarmStepNominalOneQp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RtiWarmStepNominalFixedSteps)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RtiWarmStepGpFixedSteps)->Unit(benchmark::kMillisecond);

/// The RTI's two phases alone (nominal): preparation (shooting with sensitivities, the QP
/// built) and feedback (the QP solved).
void BM_RtiPreparationNominal(benchmark::State& state) {
  const BothOcps f;
  kart::RtiOcpSolver rti;
  for (auto _ : state)
    benchmark::DoNotOptimize(rti.prepare(f.nominal_ocp, f.nominal_data, f.s0, f.plan));
}
/// Feedback with the QP tolerance 10^-range(0).
void BM_RtiFeedbackNominal(benchmark::State& state) {
  const BothOcps f;
  kart::RtiSolverSettings settings;
  settings.qp_tolerance = std::pow(10.0, -static_cast<double>(state.range(0)));
  settings.qp_polish = state.range(1) != 0;
  kart::RtiOcpSolver rti(settings);
  rti.prepare(f.nominal_ocp, f.nominal_data, f.s0, f.plan);
  int qp_iterations = 0;
  for (auto _ : state) {
    const kart::SolveResult& result = rti.feedback(f.plan.x[0]);
    qp_iterations = result.qp_iterations;
    benchmark::DoNotOptimize(result.cost);
  }
  state.counters["qp_iterations"] = qp_iterations;
}
BENCHMARK(BM_RtiPreparationNominal)->Unit(benchmark::kMicrosecond);
// Arguments: the QP tolerance's exponent (1e-8 the default), and whether the QP is polished.
BENCHMARK(BM_RtiFeedbackNominal)
    ->ArgNames({"tolerance_exponent", "polish"})
    ->Args({8, 1})
    ->Args({8, 0})
    ->Args({6, 1})
    ->Args({6, 0})
    ->Args({4, 1})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
