// The RTI SQP: iterated from a cold start it reaches Ipopt's (Gauss-Newton) solution of the
// OCP; in a receding-horizon loop each step's QP equals Ipopt's solution of that QP to
// 1e-6 with the same active set; its preparation and feedback allocate nothing, with the
// nominal model and with the local GPs (their neighbour update included); in two phases
// its command is the plan of a solve of its feedback QPs (two, with either model); a QP that
// cannot be met is a status, not a plan.

#include "controller/rti_solver.h"

#include <gtest/gtest.h>

#include <optional>

#include "common/input_error.h"
#include "controller/gp_interval_models.h"
#include "controller/nmpc.h"
#include "models/gp_model_file.h"
#include "tests/controller/controller_fixtures.h"
#include "tests/controller/ipopt_qp_reference.h"
#include "tests/test_util/allocation_counter.h"

namespace kart {
namespace {

using test::stateAt;
using test::worstViolation;

/// Converged SQP: a cold solve given many iterations.
RtiSolverSettings converging() {
  RtiSolverSettings settings;
  settings.cold_iterations = 60;
  settings.iterations = 60;
  settings.step_tolerance = 1e-9;
  return settings;
}

TEST(RtiOcpSolver, IteratedToConvergenceItReachesIpoptsSolution) {
  const test::OcpFixture f;
  const double s0 = 110.0;  // the end of the straight, a 12 m half circle ahead
  StateVector x0 = stateAt(9.0);
  x0(kEy) = -0.5;
  IpoptSolverSettings tight = test::untimedIpopt();
  tight.tolerance = 1e-9;
  tight.max_iterations = 200;
  IpoptOcpSolver ipopt(tight);
  const SolveResult reference = ipopt.solve(f.ocp, s0, x0, nullptr);
  ASSERT_EQ(reference.status, SolveStatus::kSolved);

  RtiOcpSolver rti(converging());
  const SolveResult result = rti.solve(f.ocp, s0, x0, nullptr);
  ASSERT_EQ(result.status, SolveStatus::kSolved);
  EXPECT_GT(result.iterations, 1);
  EXPECT_LT(result.iterations, 60) << "the SQP should converge, not hit its cap";
  EXPECT_LT(worstViolation(f, s0, x0, result.solution.primal), 1e-6);
  EXPECT_NEAR(result.cost, reference.cost, 1e-5 * std::abs(reference.cost));
  double worst = 0.0;
  for (int j = 0; j <= f.ocp.intervals(); ++j) {
    worst = std::max(
        worst,
        (result.solution.primal.x[j] - reference.solution.primal.x[j]).lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(RtiOcpSolver, ClosedLoopQpsMatchIpoptWithTheSameActiveSet) {
  // Receding horizon through the turn, the model as the plant: every step's QP (one per
  // step, warm-started from the last plan) handed to Ipopt as it stands. Polished: the
  // RTI does not polish by default (an interior point to 1e-8 drives as well), and only
  // the active set's exact solution is Ipopt's to 1e-6.
  const test::OcpFixture f;
  RtiSolverSettings settings;
  settings.qp_polish = true;
  RtiOcpSolver rti(settings);
  double s = 100.0;
  StateVector x = stateAt(14.0);  // too fast for the 12 m turn ahead: it must brake
  x(kEy) = 0.3;
  std::optional<OcpSolution> warm;
  int active_total = 0;
  for (int k = 0; k < 30; ++k) {
    SCOPED_TRACE(k);
    const SolveResult result = rti.solve(f.ocp, s, x, warm ? &*warm : nullptr);
    ASSERT_EQ(result.status, SolveStatus::kSolved);
    if (k % 5 == 4) {  // a sample of the QPs, warm ones only
      OcpQpSolver& qp = rti.qp();
      const Box<kStateSize>& sb = f.ocp.stateBounds();
      const Box<kInputSize>& ib = f.ocp.inputBounds();
      const auto ipopt = test::solveWithIpopt(qp, x, sb.lower, sb.upper, ib.lower, ib.upper);
      ASSERT_TRUE(ipopt.solved);
      double worst = 0.0;
      int disagreements = 0;
      const auto side = [](double z, double lower, double upper) {
        return z <= lower + 1e-7 ? -1 : z >= upper - 1e-7 ? 1 : 0;
      };
      for (int j = 0; j <= f.ocp.intervals(); ++j) {
        worst = std::max(worst, (qp.x(j) - ipopt.x[j]).lpNorm<Eigen::Infinity>());
        for (int i = 0; i < kStateSize && j > 0; ++i) {
          const int ours = side(qp.x(j)(i), sb.lower(i), sb.upper(i));
          disagreements += ours != side(ipopt.x[j](i), sb.lower(i), sb.upper(i));
          active_total += ours != 0;
        }
        if (j == f.ocp.intervals()) break;
        worst = std::max(worst, (qp.u(j) - ipopt.u[j]).lpNorm<Eigen::Infinity>());
        for (int i = 0; i < kInputSize; ++i) {
          const int ours = side(qp.u(j)(i), ib.lower(i), ib.upper(i));
          disagreements += ours != side(ipopt.u[j](i), ib.lower(i), ib.upper(i));
          active_total += ours != 0;
        }
        const auto& rows = qp.constraints(j);
        const Eigen::Vector2d ours = rows.c * qp.x(j) + rows.d * qp.u(j);
        const Eigen::Vector2d theirs = rows.c * ipopt.x[j] + rows.d * ipopt.u[j];
        for (int i = 0; i < 2; ++i) {
          const int mine = side(ours(i), rows.lower(i), rows.upper(i));
          disagreements += mine != side(theirs(i), rows.lower(i), rows.upper(i));
          active_total += mine != 0;
        }
      }
      EXPECT_LT(worst, 1e-6);  // measured 1e-10 to 2e-8
      EXPECT_EQ(disagreements, 0);
    }
    const OcpTrajectory& plan = result.solution.primal;
    const StateVector next = f.ocp.predict(f.data, s, x, plan, 0.05);
    // The distance along the centre line the model's kart covered in 50 ms, roughly.
    const double travelled = 0.05 * next(kVx);
    warm = shiftedSolution(f.ocp, result.solution, travelled);
    s += travelled;
    x = next;
    x(kTime) = 0.0;
  }
  EXPECT_GT(active_total, 10) << "the sampled QPs should have active constraints";
}

/// A warm step at s = 110.45 m: the plan solved at 110 m from 9 m/s, shifted on by 0.45 m,
/// and a measurement 5 cm off it.
struct StepOffThePlan {
  explicit StepOffThePlan(const test::OcpFixture& f) {
    RtiOcpSolver start;
    const SolveResult first = start.solve(f.ocp, 110.0, stateAt(9.0), nullptr);
    EXPECT_EQ(first.status, SolveStatus::kSolved);
    warm = shiftedSolution(f.ocp, first.solution, 0.45);
    x = stateAt(9.0);
    x(kEy) += 0.05;
  }
  OcpSolution warm;
  StateVector x;
};

// A warm solve's second QP is skipped when the first QP's solution has no shooting defect
// above defect_tolerance: then the solve is the one-QP RTI's, to the bit.
TEST(RtiOcpSolver, ASecondQpIsSkippedOnlyWhenTheFirstLeavesNoDefect) {
  const test::OcpFixture f;
  const StepOffThePlan step(f);
  const OcpSolution& warm = step.warm;
  const StateVector& x = step.x;
  const auto solveWith = [&](double defect_tolerance, int iterations) {
    RtiSolverSettings settings;
    settings.defect_tolerance = defect_tolerance;
    settings.iterations = iterations;
    RtiOcpSolver rti(settings);
    return rti.solve(f.ocp, 110.45, x, &warm);
  };
  const SolveResult every = solveWith(0.0, 2);
  const SolveResult lenient = solveWith(1e3, 2);
  const SolveResult one_qp = solveWith(0.0, 1);
  EXPECT_EQ(every.iterations, 2);
  EXPECT_EQ(lenient.iterations, 1);
  for (int j = 0; j < f.ocp.intervals(); ++j) {
    EXPECT_EQ(lenient.solution.primal.u[j], one_qp.solution.primal.u[j]) << j;
  }
  EXPECT_NE(every.solution.primal.u[0], one_qp.solution.primal.u[0]);
  RtiSolverSettings bad;
  bad.defect_tolerance = -1.0;
  EXPECT_THROW(validateRtiSolverSettings(bad, "rti"), InputError);
}

TEST(RtiOcpSolver, InTwoPhasesItSolvesWhatOnePhaseSolves) {
  const test::OcpFixture f;
  const StepOffThePlan step(f);
  const OcpSolution& warm = step.warm;
  const StateVector& x = step.x;
  RtiSolverSettings every;
  every.defect_tolerance = 0.0;  // both QPs, whatever the defect
  every.feedback_qps = 1;        // the real-time iteration's feedback
  RtiOcpSolver one_phase(every);
  const SolveResult whole = one_phase.solve(f.ocp, 110.45, x, &warm);
  ASSERT_EQ(whole.iterations, 2);

  // Feedback: the first QP alone, the plan of a one-QP solve; after the command the second,
  // and the plan is the whole solve's, to the bit.
  RtiOcpSolver two_phase(every);
  ASSERT_TRUE(two_phase.prepareSolve(f.ocp, f.data, 110.45, warm));
  const SolveResult fed = two_phase.solvePrepared(f.ocp, f.data, 110.45, x, warm);
  EXPECT_EQ(fed.iterations, 1);
  RtiSolverSettings one_qp = every;
  one_qp.iterations = 1;
  RtiOcpSolver single(one_qp);
  const SolveResult first_qp = single.solve(f.ocp, 110.45, x, &warm);
  for (int j = 0; j < f.ocp.intervals(); ++j) {
    EXPECT_EQ(fed.solution.primal.u[j], first_qp.solution.primal.u[j]) << j;
  }
  OcpSolution refined = fed.solution;
  EXPECT_EQ(two_phase.refinePrepared(f.ocp, f.data, 110.45, refined), 1);
  for (int j = 0; j < f.ocp.intervals(); ++j) {
    EXPECT_EQ(refined.primal.u[j], whole.solution.primal.u[j]) << j;
    EXPECT_EQ(refined.primal.x[j + 1], whole.solution.primal.x[j + 1]) << j;
  }
  EXPECT_EQ(two_phase.refinePrepared(f.ocp, f.data, 110.45, refined), 0);  // once only

  // With both QPs in the feedback it is the whole solve; a preparation for another warm
  // start (or none) makes solvePrepared() solve whole.
  RtiSolverSettings late = every;
  late.feedback_qps = 2;
  RtiOcpSolver both(late);
  ASSERT_TRUE(both.prepareSolve(f.ocp, f.data, 110.45, warm));
  const SolveResult all = both.solvePrepared(f.ocp, f.data, 110.45, x, warm);
  EXPECT_EQ(all.iterations, 2);
  EXPECT_EQ(all.solution.primal.u[0], whole.solution.primal.u[0]);
  const OcpSolution other = warm;
  const SolveResult unprepared = both.solvePrepared(f.ocp, f.data, 110.45, x, other);
  EXPECT_EQ(unprepared.iterations, 2);
  EXPECT_EQ(unprepared.solution.primal.u[0], whole.solution.primal.u[0]);
  RtiSolverSettings bad;
  bad.feedback_qps = 0;
  EXPECT_THROW(validateRtiSolverSettings(bad, "rti"), InputError);
}

TEST(RtiOcpSolver, PreparationAndFeedbackAllocateNothing) {
  if (!test::countingAllocations()) GTEST_SKIP() << "no allocation counter under ASan";
  const test::OcpFixture f;
  RtiOcpSolver rti;
  const StateVector x0 = stateAt(9.0);
  const SolveResult first = rti.solve(f.ocp, 110.0, x0, nullptr);  // sizes everything
  ASSERT_EQ(first.status, SolveStatus::kSolved);
  const OcpSolution warm = shiftedSolution(f.ocp, first.solution, 0.45);
  const long before = test::heapAllocations();
  const bool prepared = rti.prepare(f.ocp, f.data, 110.45, warm.primal);
  const SolveResult& result = rti.feedback(x0);
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_TRUE(prepared);
  EXPECT_EQ(result.status, SolveStatus::kSolved);
}

/// The LbNMPC's OCP on the shipped GP model (local GPs per node, the cautious penalty on
/// their std), on the fixture's track.
struct GpOcpFixture {
  test::OcpFixture f;
  GpModelFile model = loadGpModel(std::string(KART_SOURCE_DIR) + "/models/gp/indoor180.json");
  SodGpModel sod{model};
  SpatialDynamics dynamics{sod, f.track};
  GpIntervalModels nodes{model, GpControllerSettings{}};
  Ocp ocp{OcpSettings{}, dynamics, f.reference, f.params,
          OcpOptions{.interval_models = &nodes,
                     .penalty = gpUncertaintyPenalty(model, GpControllerSettings{})}};
  OcpData data = ocp.createData();
  /// The local GPs of `data`.
  const GpIntervalModelsData& localGps() const { return GpIntervalModelsData::of(data); }
  /// A cold solve by `rti` from x0 at s = 110 m (which sizes `rti`), its plan shifted by
  /// 0.45 m: the next step's warm start. `solved` says whether the cold solve succeeded.
  OcpSolution warmStartFrom(RtiOcpSolver& rti, const StateVector& x0, bool& solved) {
    ocp.prepare(data, ocp.coldStart(x0));
    const SolveResult first = rti.solve(ocp, data, 110.0, x0, nullptr);
    solved = first.status == SolveStatus::kSolved;
    return shiftedSolution(ocp, first.solution, 0.45);
  }
};

TEST(RtiOcpSolver, TheLbNmpcsCommandComesFromItsSecondQp) {
  // With per-interval models the feedback is two of the three QPs by default: the command
  // is the plan of a two-QP solve, to the bit, and the third QP runs after it is sent.
  GpOcpFixture g;
  const Ocp& ocp = g.ocp;
  const StateVector x0 = stateAt(9.0);
  RtiOcpSolver cold;
  bool solved = false;
  const OcpSolution warm = g.warmStartFrom(cold, x0, solved);
  ASSERT_TRUE(solved);
  StateVector x = x0;
  x(1) += 0.05;  // the measurement off the plan: every QP moves it
  ocp.prepare(g.data, warm.primal);

  RtiSolverSettings two_qps;
  two_qps.interval_model_iterations = 2;
  RtiOcpSolver whole(two_qps);
  const SolveResult two = whole.solve(ocp, g.data, 110.45, x, &warm);
  ASSERT_EQ(two.iterations, 2);

  RtiOcpSolver rti;  // the defaults
  ASSERT_TRUE(rti.prepareSolve(ocp, g.data, 110.45, warm));
  const SolveResult fed = rti.solvePrepared(ocp, g.data, 110.45, x, warm);
  EXPECT_EQ(fed.iterations, 2);
  for (int j = 0; j < ocp.intervals(); ++j) {
    EXPECT_EQ(fed.solution.primal.u[j], two.solution.primal.u[j]) << j;
  }
  OcpSolution refined = fed.solution;
  EXPECT_EQ(rti.refinePrepared(ocp, g.data, 110.45, refined), 1);
}

TEST(RtiOcpSolver, AGpStepAllocatesNothingEither) {
  // The LbNMPC's step: the OCP's preparation (the local GPs' neighbour update), then the
  // RTI's preparation and feedback, with the shipped model.
  if (!test::countingAllocations()) GTEST_SKIP() << "no allocation counter under ASan";
  GpOcpFixture g;
  const Ocp& ocp = g.ocp;
  const StateVector x0 = stateAt(9.0);
  RtiOcpSolver rti;
  bool solved = false;
  const OcpSolution warm = g.warmStartFrom(rti, x0, solved);  // sizes everything
  ASSERT_TRUE(solved);
  const long before = test::heapAllocations();
  ocp.prepare(g.data, warm.primal);
  const bool prepared = rti.prepare(ocp, g.data, 110.45, warm.primal);
  const SolveResult& result = rti.feedback(x0);
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_TRUE(prepared);
  EXPECT_EQ(result.status, SolveStatus::kSolved);
  EXPECT_GT(g.localGps().factorisations(), 0);
}

TEST(RtiOcpSolver, ReservedEvenTheFirstGpStepAllocatesNothing) {
  // A controller sizes everything before its loop (its OCP data at construction, the
  // RTI by reserve()): the run's first step, with every neighbour set new, allocates
  // nothing either.
  if (!test::countingAllocations()) GTEST_SKIP() << "no allocation counter under ASan";
  GpOcpFixture g;
  const Ocp& ocp = g.ocp;
  RtiOcpSolver rti;
  rti.reserve(ocp);
  const StateVector x0 = stateAt(9.0);
  const OcpTrajectory guess = ocp.coldStart(x0);
  const long before = test::heapAllocations();
  ocp.prepare(g.data, guess);
  const bool prepared = rti.prepare(ocp, g.data, 110.0, guess);
  const SolveResult& result = rti.feedback(x0);
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_TRUE(prepared);
  EXPECT_EQ(result.status, SolveStatus::kSolved);
  EXPECT_EQ(g.localGps().factorisations(), 2 * ocp.intervals());  // every set new
}

/// Allocations of the NMPC's two phases (NmpcController::step, then prepare) over a run
/// down the fixture's bottom straight at 8 m/s, each measurement where the last plan said,
/// after `warm_up` steps that size everything.
long twoPhaseLoopAllocations(const Ocp& ocp, const KartParams& params, int steps, int warm_up) {
  RtiOcpSolver rti;
  rti.reserve(ocp);
  NmpcSettings settings;
  settings.launch_warm_up = false;
  NmpcController nmpc(settings, ocp, rti, params);
  Observation o;
  o.x = 5.0;
  o.y = -12.0;
  o.vx = 8.0;
  long allocations = 0;
  for (int k = 0; k < warm_up + steps; ++k) {
    const long before = test::heapAllocations();
    const NmpcStep step = nmpc.step(o);
    const NmpcPreparation preparation = nmpc.prepare();
    if (k >= warm_up) allocations += test::heapAllocations() - before;
    EXPECT_EQ(step.source, CommandSource::kSolver) << k;
    EXPECT_TRUE(preparation.prepared) << k;
    o.x += ocp.distanceAtTime(*step.plan, settings.control_period_s);
    o.vx = step.plan->x[0](kVx);
    o.time += settings.control_period_s;
  }
  EXPECT_EQ(nmpc.preparedSteps(), warm_up + steps - 1);
  return allocations;
}

TEST(RtiOcpSolver, TheNmpcsTwoPhasesAllocateNothingNominalOrGp) {
  if (!test::countingAllocations()) GTEST_SKIP() << "no allocation counter under ASan";
  test::OcpFixture f;
  EXPECT_EQ(twoPhaseLoopAllocations(f.ocp, f.params, 40, 3), 0);
  GpOcpFixture g;
  EXPECT_EQ(twoPhaseLoopAllocations(g.ocp, g.f.params, 40, 3), 0);
}

TEST(RtiOcpSolver, AStateItCannotLeaveInTimeIsAStatusNotAPlan) {
  const test::OcpFixture f;
  RtiSolverSettings settings;
  settings.rescue = false;
  RtiOcpSolver rti(settings);
  StateVector x0 = stateAt(9.0);
  x0(kVy) = 12.0;  // |vy| <= 3 m/s from the first node on: out of reach in 0.3 m
  const SolveResult result = rti.solve(f.ocp, 20.0, x0, nullptr);
  EXPECT_EQ(result.status, SolveStatus::kInfeasible);
}

/// A rescue that records its calls and answers with the cold start, "solved".
class RecordingRescue final : public OcpSolver {
 public:
  explicit RecordingRescue(int* calls) : calls_(calls) {}
  using OcpSolver::solve;
  SolveResult solve(const Ocp& ocp, const OcpData&, double, const StateVector& x0,
                    const OcpSolution*) override {
    ++*calls_;
    SolveResult result;
    result.status = SolveStatus::kSolved;
    result.solution.primal = ocp.coldStart(x0);
    return result;
  }
  std::string name() const override { return "recording"; }

 private:
  int* calls_;
};

TEST(RtiOcpSolver, AQpAtItsIterationCapIsAFeasiblePlanNotARescue) {
  const test::OcpFixture f;
  int calls = 0;
  RtiSolverSettings settings;
  settings.qp_max_iterations = 2;  // primal feasible by then, the complementarity not yet
  RtiOcpSolver rti(settings, std::make_unique<RecordingRescue>(&calls));
  const StateVector x0 = stateAt(9.0);
  const SolveResult capped = rti.solve(f.ocp, 20.0, x0, nullptr);
  EXPECT_EQ(calls, 0);
  EXPECT_FALSE(capped.rescued);
  EXPECT_EQ(capped.status, SolveStatus::kIterationLimit);
  EXPECT_LE(capped.constraint_violation, std::sqrt(settings.qp_tolerance));
  EXPECT_EQ(capped.iterations, 1);  // no further SQP iteration from an unproven QP
  // The plan is the QP's iterate: node 0 the measurement, the dynamics linearised met.
  EXPECT_EQ(capped.solution.primal.x[0], x0);
  for (int j = 0; j < f.ocp.intervals(); ++j) {
    EXPECT_EQ(capped.solution.primal.u[j], rti.qp().u(j)) << j;
  }
}

TEST(RtiOcpSolver, AFailedSolveGoesToTheRescueAndSaysSo) {
  const test::OcpFixture f;
  int calls = 0;
  RtiOcpSolver rti(RtiSolverSettings{}, std::make_unique<RecordingRescue>(&calls));
  StateVector x0 = stateAt(9.0);
  const SolveResult fine = rti.solve(f.ocp, 20.0, x0, nullptr);
  EXPECT_EQ(calls, 0);  // no rescue for a solve that works
  EXPECT_FALSE(fine.rescued);
  x0(kVy) = 12.0;  // the infeasible QP of the test above
  const SolveResult rescued = rti.solve(f.ocp, 20.0, x0, nullptr);
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(rescued.rescued);
  EXPECT_EQ(rescued.status, SolveStatus::kSolved);
}

}  // namespace
}  // namespace kart
