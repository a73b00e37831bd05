// The NMPC loop: launch rule, fresh plans, and what happens when the solver fails (the
// last plan, moved on) or keeps failing (a latched safe stop), or a measurement is NaN; the
// two phases (prepare() after a command, the feedback at the measurement).

#include "controller/nmpc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>

#include "controller/ipopt_solver.h"
#include "controller/rti_solver.h"
#include "models/nominal_model.h"
#include "tests/controller/controller_fixtures.h"
#include "tests/tracks/track_fixtures.h"

namespace kart {
namespace {

/// Ipopt, until told to fail: then every solve reports kFailed with no solution.
class FailingSolver final : public OcpSolver {
 public:
  using OcpSolver::solve;
  SolveResult solve(const Ocp& ocp, const OcpData& data, double s0, const StateVector& x0,
                    const OcpSolution* warm_start) override {
    ++calls;
    warm_started = warm_start != nullptr;
    warm_has_duals = warm_started && warm_start->has_duals;
    if (warm_started) warm_primal = warm_start->primal;
    if (failing) return SolveResult{};
    SolveResult result = ipopt.solve(ocp, data, s0, x0, warm_start);
    if (capped_violation >= 0.0) {  // pretend the iteration cap stopped it there
      result.status = SolveStatus::kIterationLimit;
      result.constraint_violation = capped_violation;
    }
    return result;
  }
  std::string name() const override { return "failing"; }
  IpoptOcpSolver ipopt{test::untimedIpopt()};
  bool failing = false;
  double capped_violation = -1.0;  ///< >= 0: report kIterationLimit with this violation
  int calls = 0;
  bool warm_started = false;    ///< the last call had a warm start
  bool warm_has_duals = false;  ///< and it had duals
  OcpTrajectory warm_primal;    ///< the last warm start's primal
};

using Fixture = test::OcpFixture;

/// On the bottom straight (y = -12), heading +x, at `vx`, at time `t`.
Observation onStraight(double x, double vx, double t) {
  Observation o;
  o.time = t;
  o.x = x;
  o.y = -12.0;
  o.vx = vx;
  return o;
}

TEST(NmpcController, LaunchesBelowTheLaunchSpeedThenSolves) {
  Fixture f;
  FailingSolver solver;
  NmpcSettings settings;
  settings.launch_warm_up = false;
  NmpcController nmpc(settings, f.ocp, solver, f.params);
  const NmpcStep launch = nmpc.step(onStraight(5.0, 1.0, 0.0));
  EXPECT_EQ(launch.source, CommandSource::kLaunch);
  EXPECT_EQ(launch.command.acc, NmpcSettings{}.launch_acceleration_mps2);
  EXPECT_FALSE(launch.solve_status.has_value());
  EXPECT_EQ(solver.calls, 0);
  const NmpcStep solved = nmpc.step(onStraight(5.5, 8.0, 0.05));
  EXPECT_FALSE(solver.warm_started);  // nothing to start from: a cold solve
  EXPECT_EQ(solved.source, CommandSource::kSolver);
  ASSERT_TRUE(solved.solve_status.has_value());
  EXPECT_EQ(*solved.solve_status, SolveStatus::kSolved);
  ASSERT_NE(solved.plan, nullptr);
  // The command is the plan one control period ahead.
  const StateVector ahead = f.ocp.stateAtTime(*solved.plan, 0.05);
  EXPECT_DOUBLE_EQ(solved.command.acc, ahead(kAcc));
  EXPECT_DOUBLE_EQ(solved.command.steer, ahead(kSteer));
  EXPECT_GT(solved.command.acc, launch.command.acc);  // straight ahead: speed up
}

TEST(NmpcController, WarmsUpDuringTheLaunchAndTakesOverFromTheWarmUpsPlan) {
  Fixture f;
  FailingSolver solver;
  NmpcController nmpc(NmpcSettings{}, f.ocp, solver, f.params);
  const Observation standing = onStraight(5.0, 0.0, 0.0);
  const NmpcStep first = nmpc.step(standing);
  EXPECT_EQ(first.source, CommandSource::kLaunch);
  EXPECT_EQ(first.command.acc, NmpcSettings{}.launch_acceleration_mps2);
  EXPECT_EQ(first.plan, nullptr);  // solved, not applied
  ASSERT_TRUE(first.solve_status.has_value());
  EXPECT_EQ(*first.solve_status, SolveStatus::kSolved);
  // The first warm-up starts from the OCP's cold start, as a primal warm start.
  EXPECT_EQ(solver.calls, 1);
  ASSERT_TRUE(solver.warm_started);
  EXPECT_FALSE(solver.warm_has_duals);
  const OcpTrajectory cold = f.ocp.coldStart(solver.warm_primal.x.front());
  ASSERT_EQ(solver.warm_primal.x.size(), cold.x.size());
  for (std::size_t j = 0; j < cold.x.size(); ++j) {
    EXPECT_EQ(solver.warm_primal.x[j], cold.x[j]) << j;
  }
  EXPECT_EQ(solver.warm_primal.x.front()(kVx), f.ocp.settings().bounds.vx_min);  // clamped

  // The next launch tick starts from the warm-up's plan (Ipopt: with its duals).
  const NmpcStep second = nmpc.step(onStraight(5.05, 1.0, 0.05));
  EXPECT_EQ(second.source, CommandSource::kLaunch);
  EXPECT_TRUE(solver.warm_started);
  EXPECT_TRUE(solver.warm_has_duals);
  // A failed warm-up is no failure of the controller (the launch rule drives), and the
  // next one starts from the cold start again.
  solver.failing = true;
  const NmpcStep failed = nmpc.step(onStraight(5.1, 1.5, 0.1));
  EXPECT_EQ(failed.source, CommandSource::kLaunch);
  EXPECT_EQ(*failed.solve_status, SolveStatus::kFailed);
  EXPECT_EQ(nmpc.failures(), 0);
  solver.failing = false;
  ASSERT_EQ(nmpc.step(onStraight(5.2, 2.0, 0.15)).source, CommandSource::kLaunch);
  EXPECT_FALSE(solver.warm_has_duals);  // the cold start again
  // At the launch speed the NMPC takes over, warm-started from the last warm-up.
  const NmpcStep handover = nmpc.step(onStraight(5.3, 3.5, 0.2));
  EXPECT_EQ(handover.source, CommandSource::kSolver);
  EXPECT_TRUE(solver.warm_has_duals);
  ASSERT_NE(handover.plan, nullptr);
  EXPECT_EQ(solver.calls, 5);
}

TEST(NmpcController, FailedSolvesFallBackOnTheLastPlanThenLatchASafeStop) {
  Fixture f;
  FailingSolver solver;
  NmpcSettings settings;
  settings.max_consecutive_failures = 3;
  NmpcController nmpc(settings, f.ocp, solver, f.params);
  const NmpcStep good = nmpc.step(onStraight(5.0, 8.0, 0.0));
  ASSERT_EQ(good.source, CommandSource::kSolver);
  const OcpTrajectory plan = *good.plan;

  solver.failing = true;
  for (int k = 1; k <= settings.max_consecutive_failures; ++k) {
    const double t = 0.05 * k;
    const NmpcStep step = nmpc.step(onStraight(5.0 + 8.0 * t, 8.0, t));
    EXPECT_EQ(step.source, CommandSource::kFallback) << "failure " << k;
    // The last good plan, moved on by the time since it was made.
    const StateVector ahead = f.ocp.stateAtTime(plan, t + settings.control_period_s);
    EXPECT_DOUBLE_EQ(step.command.acc, ahead(kAcc));
    EXPECT_DOUBLE_EQ(step.command.steer, ahead(kSteer));
    EXPECT_EQ(nmpc.consecutiveFailures(), k);
  }
  const NmpcStep stop = nmpc.step(onStraight(5.0 + 8.0 * 0.2, 8.0, 0.2));
  EXPECT_EQ(stop.source, CommandSource::kSafeStop);
  EXPECT_EQ(stop.command.acc, -settings.safe_stop_deceleration_mps2);
  EXPECT_EQ(stop.command.tv, 0.0);
  EXPECT_TRUE(nmpc.safeStopLatched());

  // Latched: even a recovered solver does not take over again.
  solver.failing = false;
  const int calls = solver.calls;
  const NmpcStep after = nmpc.step(onStraight(8.0, 7.5, 0.25));
  EXPECT_EQ(after.source, CommandSource::kSafeStop);
  EXPECT_EQ(after.command.steer, stop.command.steer);  // the steering is held
  EXPECT_EQ(solver.calls, calls);
  EXPECT_EQ(nmpc.failures(), settings.max_consecutive_failures + 1);
}

TEST(NmpcController, AFailedSolveIsPlannedByTheBackupAndTheNextWarmStartsFromIt) {
  Fixture f;
  FailingSolver primary, backup;
  NmpcController nmpc(NmpcSettings{}, f.ocp, primary, f.params);
  nmpc.setBackup(f.ocp, backup);
  ASSERT_EQ(nmpc.step(onStraight(5.0, 8.0, 0.0)).source, CommandSource::kSolver);
  EXPECT_EQ(backup.calls, 0);  // only when the primary fails

  primary.failing = true;
  for (int k = 1; k <= 8; ++k) {  // more than max_consecutive_failures (5)
    const double t = 0.05 * k;
    const NmpcStep step = nmpc.step(onStraight(5.0 + 8.0 * t, 8.0, t));
    ASSERT_EQ(step.source, CommandSource::kBackup) << k;
    ASSERT_TRUE(step.solve_status.has_value());
    EXPECT_EQ(*step.solve_status, SolveStatus::kFailed);  // the primary's status is logged
    ASSERT_NE(step.plan, nullptr);
    const StateVector ahead = f.ocp.stateAtTime(*step.plan, 0.05);
    EXPECT_DOUBLE_EQ(step.command.acc, ahead(kAcc));
    EXPECT_TRUE(step.predicted_velocity.has_value());
  }
  EXPECT_EQ(nmpc.failures(), 8);
  EXPECT_EQ(nmpc.backups(), 8);
  EXPECT_EQ(nmpc.consecutiveFailures(), 0);  // a backup plan is a plan: no safe stop
  EXPECT_FALSE(nmpc.safeStopLatched());

  // Both failing: the last plan, moved on, as without a backup.
  backup.failing = true;
  EXPECT_EQ(nmpc.step(onStraight(9.0, 8.0, 0.45)).source, CommandSource::kFallback);
  EXPECT_EQ(nmpc.consecutiveFailures(), 1);
  EXPECT_EQ(nmpc.backups(), 8);
  // The primary back: it plans again, warm-started from the backup's last plan.
  primary.failing = false;
  backup.failing = false;
  const int backup_calls = backup.calls;
  EXPECT_EQ(nmpc.step(onStraight(9.4, 8.0, 0.5)).source, CommandSource::kSolver);
  EXPECT_EQ(backup.calls, backup_calls);
}

TEST(NmpcController, UsesAnIterationCappedPlanOnlyIfItIsFeasible) {
  Fixture f;
  FailingSolver solver;
  NmpcController nmpc(NmpcSettings{}, f.ocp, solver, f.params);
  ASSERT_EQ(nmpc.step(onStraight(5.0, 8.0, 0.0)).source, CommandSource::kSolver);
  solver.capped_violation = 1e-7;  // feasible: only optimality unproven
  const NmpcStep feasible = nmpc.step(onStraight(5.4, 8.0, 0.05));
  EXPECT_EQ(feasible.source, CommandSource::kSolver);
  EXPECT_EQ(*feasible.solve_status, SolveStatus::kIterationLimit);
  solver.capped_violation = 0.1;  // the dynamics not yet met: not a plan to follow
  EXPECT_EQ(nmpc.step(onStraight(5.8, 8.0, 0.1)).source, CommandSource::kFallback);
  EXPECT_EQ(nmpc.consecutiveFailures(), 1);
}

TEST(NmpcController, FirstSolveFailingBrakesRatherThanGuessing) {
  Fixture f;
  FailingSolver solver;
  solver.failing = true;
  NmpcController nmpc(NmpcSettings{}, f.ocp, solver, f.params);
  const NmpcStep step = nmpc.step(onStraight(5.0, 8.0, 0.0));
  EXPECT_EQ(step.source, CommandSource::kSafeStop);
  EXPECT_LT(step.command.acc, 0.0);
  EXPECT_FALSE(nmpc.safeStopLatched());  // one failure is not yet too many
}

TEST(NmpcController, NonFiniteMeasurementNeverReachesTheSolverOrTheCommand) {
  Fixture f;
  FailingSolver solver;
  NmpcController nmpc(NmpcSettings{}, f.ocp, solver, f.params);
  ASSERT_EQ(nmpc.step(onStraight(5.0, 8.0, 0.0)).source, CommandSource::kSolver);
  const int calls = solver.calls;
  Observation broken = onStraight(5.4, 8.0, 0.05);
  broken.vy = std::numeric_limits<double>::quiet_NaN();
  const NmpcStep step = nmpc.step(broken);
  EXPECT_EQ(step.source, CommandSource::kFallback);
  EXPECT_EQ(solver.calls, calls);
  EXPECT_TRUE(isFinite(step.command));
  EXPECT_EQ(nmpc.consecutiveFailures(), 1);
}

TEST(NmpcController, APreparedStepRunsOneQpAndPlansAsTheWholeStepDoes) {
  Fixture f;
  RtiSolverSettings one_qp;
  one_qp.feedback_qps = 1;  // the real-time iteration's feedback: the first QP alone
  RtiOcpSolver one_phase_solver(one_qp), two_phase_solver(one_qp);
  NmpcSettings settings;
  settings.launch_warm_up = false;
  NmpcController one_phase(settings, f.ocp, one_phase_solver, f.params);
  // On the same OCP: each controller holds the data of its own solves.
  NmpcController two_phase(settings, f.ocp, two_phase_solver, f.params);
  // Down the bottom straight at 8 m/s, each measurement where the last plan said.
  Observation o = onStraight(5.0, 8.0, 0.0);
  double largest_difference = 0.0;
  for (int k = 0; k < 20; ++k) {
    const NmpcStep whole = one_phase.step(o);
    const NmpcStep fed = two_phase.step(o);
    ASSERT_EQ(fed.source, CommandSource::kSolver) << k;
    ASSERT_EQ(whole.source, CommandSource::kSolver) << k;
    if (k > 0) {
      EXPECT_EQ(fed.iterations, 1) << k;  // the feedback is the first QP alone
      EXPECT_LT(fed.feedback_seconds, fed.solve_seconds + 1e-12);
      largest_difference =
          std::max(largest_difference, std::abs(fed.command.acc - whole.command.acc));
    }
    EXPECT_EQ(two_phase.preparedSteps(), k);
    const NmpcPreparation preparation = two_phase.prepare();
    EXPECT_TRUE(preparation.prepared);
    EXPECT_GT(preparation.seconds, 0.0);
    const double ahead = f.ocp.distanceAtTime(*fed.plan, settings.control_period_s);
    EXPECT_GT(ahead, 0.3);  // about 8 m/s for 0.05 s
    o = onStraight(o.x + ahead, fed.plan->x[0](kVx), o.time + settings.control_period_s);
  }
  // The same problem, solved in two phases: the commands agree (1 % of the acceleration's
  // range).
  EXPECT_LT(largest_difference,
            0.01 * (f.ocp.settings().bounds.acc_max - f.ocp.settings().bounds.acc_min));

  // A measurement far from where the step was prepared for: the whole step runs.
  const long prepared = two_phase.preparedSteps();
  const NmpcStep far = two_phase.step(onStraight(o.x + 2.0, o.vx, o.time));
  EXPECT_EQ(far.source, CommandSource::kSolver);
  EXPECT_EQ(two_phase.preparedSteps(), prepared);
}

TEST(NmpcController, AOnePhaseSolverIsSolvedWholeAfterAPreparation) {
  Fixture f;
  FailingSolver solver;
  NmpcSettings settings;
  settings.launch_warm_up = false;
  NmpcController nmpc(settings, f.ocp, solver, f.params);
  ASSERT_EQ(nmpc.step(onStraight(5.0, 8.0, 0.0)).source, CommandSource::kSolver);
  const NmpcPreparation preparation = nmpc.prepare();
  EXPECT_TRUE(preparation.prepared);  // the OCP's part: the solver has no phase of its own
  const NmpcStep next = nmpc.step(onStraight(5.4, 8.0, 0.05));
  EXPECT_EQ(next.source, CommandSource::kSolver);
  EXPECT_EQ(solver.calls, 2);
  EXPECT_TRUE(solver.warm_started);  // from the prepared warm start
  EXPECT_EQ(nmpc.preparedSteps(), 1);
}

}  // namespace
}  // namespace kart
