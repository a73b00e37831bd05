// The safety supervisor on its own: which observations it takes, when it sends the safe
// command, and that what it sends is always finite, in range and rate-limited.

#include "controller/hardware/safety_supervisor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tests/test_util/input_error_assertions.h"

namespace kart {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPeriod = 0.05;

Observation at(double t, double vx = 8.0) {
  Observation o;
  o.time = t;
  o.vx = vx;
  return o;
}

TEST(SafetySupervisor, RejectsNaNOutOfRangeAndOlderObservationsAndCountsThem) {
  SafetySupervisor supervisor({}, CommandLimits{});
  EXPECT_EQ(supervisor.offer(at(0.0)), ObservationVerdict::kAccepted);
  Observation nan = at(0.05);
  nan.yaw_rate = kNaN;
  EXPECT_EQ(supervisor.offer(nan), ObservationVerdict::kNotFinite);
  Observation infinite = at(0.05);
  infinite.x = std::numeric_limits<double>::infinity();
  EXPECT_EQ(supervisor.offer(infinite), ObservationVerdict::kNotFinite);
  EXPECT_EQ(supervisor.offer(at(0.05, 95.0)), ObservationVerdict::kOutOfRange);  // 342 km/h
  Observation spinning = at(0.05);
  spinning.yaw_rate = 12.0;
  EXPECT_EQ(supervisor.offer(spinning), ObservationVerdict::kOutOfRange);
  EXPECT_EQ(supervisor.offer(at(0.0)), ObservationVerdict::kNotNewer);   // a repeat
  EXPECT_EQ(supervisor.offer(at(-1.0)), ObservationVerdict::kNotNewer);  // time going back
  EXPECT_EQ(supervisor.offer(at(0.05, 9.0)), ObservationVerdict::kAccepted);
  const SupervisorEvents& e = supervisor.events();
  EXPECT_EQ(e.accepted, 2);
  EXPECT_EQ(e.not_finite, 2);
  EXPECT_EQ(e.out_of_range, 2);
  EXPECT_EQ(e.not_newer, 2);
  ASSERT_TRUE(supervisor.fresh(0.05));
  EXPECT_EQ(supervisor.fresh(0.05)->vx, 9.0);  // the rejected ones never became the latest
}

TEST(SafetySupervisor, WithoutFreshObservationsTheSafeCommandFollowsWithinTwoPeriods) {
  SafetySupervisor supervisor({}, CommandLimits{});
  const Command cruise{1.0, 0.2, 0.5};
  double t = 0.0;
  for (; t < 1.0; t += kPeriod) {
    supervisor.offer(at(t));
    supervisor.command(t, cruise, SolveOutcome::kSucceeded);
  }
  ASSERT_EQ(supervisor.lastReason(), SafeReason::kNone);
  // The observations stop (the last at t - period). One period on, the latest is still
  // fresh; the next is stale.
  const Command first = supervisor.command(t, cruise, SolveOutcome::kSucceeded);
  EXPECT_EQ(supervisor.lastReason(), SafeReason::kNone);
  EXPECT_EQ(first.acc, cruise.acc);
  const Command second = supervisor.command(t + kPeriod, cruise, SolveOutcome::kSucceeded);
  EXPECT_EQ(supervisor.lastReason(), SafeReason::kStale);
  // Brake (as fast as the rate limit allows: 100 m/s^3 x 50 ms covers 1 -> -3 at once),
  // hold the steering, no torque vectoring (at most 40 m/s^3 down from 0.5).
  EXPECT_DOUBLE_EQ(second.acc, -3.0);
  EXPECT_DOUBLE_EQ(second.steer, 0.2);
  EXPECT_DOUBLE_EQ(second.tv, 0.0);
  EXPECT_EQ(supervisor.events().stale_commands, 1);
  // A fresh observation again: the controller's command goes out again.
  supervisor.offer(at(t + 2 * kPeriod));
  supervisor.command(t + 2 * kPeriod, cruise, SolveOutcome::kSucceeded);
  EXPECT_EQ(supervisor.lastReason(), SafeReason::kNone);
}

/// A supervisor that allows 3 failed solves in a row, driven one control period at a time.
class SolverFailures : public ::testing::Test {
 protected:
  SolverFailures() : supervisor_(settings(), CommandLimits{}) {}
  static SupervisorSettings settings() {
    SupervisorSettings s;
    s.max_solver_failures = 3;
    return s;
  }
  /// One period: a fresh observation (unless `observed` is false), then the command.
  Command step(SolveOutcome solve, bool observed = true) {
    if (observed) supervisor_.offer(at(t_));
    const Command c = supervisor_.command(t_, cruise_, solve);
    t_ += kPeriod;
    return c;
  }

  SafetySupervisor supervisor_;
  const Command cruise_{1.0, 0.1, 0.0};
  double t_ = 0.0;
};

TEST_F(SolverFailures, RepeatedOnesMakeTheSafeCommand) {
  step(SolveOutcome::kSucceeded);
  // The controller's fallback still drives.
  EXPECT_EQ(step(SolveOutcome::kFailed).acc, cruise_.acc);
  EXPECT_EQ(step(SolveOutcome::kFailed).acc, cruise_.acc);
  EXPECT_LT(step(SolveOutcome::kFailed).acc, 0.0);  // the third in a row
  EXPECT_EQ(supervisor_.lastReason(), SafeReason::kSolverFailures);
  EXPECT_EQ(supervisor_.events().solver_failures, 3);
  EXPECT_EQ(supervisor_.events().failure_commands, 1);
  step(SolveOutcome::kSucceeded);
  EXPECT_EQ(supervisor_.lastReason(), SafeReason::kNone);  // a good solve ends it
}

// A period without a solve (a late observation: nothing to solve from) is neither a failure nor
// a success: the run of failures goes on after it. CI once saw the count restart at such a tick,
// and two of the NMPC's own braking commands went out as "none".
TEST_F(SolverFailures, APeriodWithoutASolveDoesNotEndARun) {
  for (int k = 0; k < 3; ++k) step(SolveOutcome::kFailed);
  ASSERT_EQ(supervisor_.lastReason(), SafeReason::kSolverFailures);
  // No observation for two periods: stale, and no solve.
  step(SolveOutcome::kNotRun, false);
  step(SolveOutcome::kNotRun, false);
  EXPECT_EQ(supervisor_.lastReason(), SafeReason::kStale);
  step(SolveOutcome::kFailed);
  EXPECT_EQ(supervisor_.lastReason(), SafeReason::kSolverFailures);
  EXPECT_EQ(supervisor_.events().solver_failures, 4);
  step(SolveOutcome::kSucceeded);
  EXPECT_EQ(supervisor_.lastReason(), SafeReason::kNone);
}

// Nor does a period without a solve add to a run: two failures and one without a solve are
// not three failures.
TEST_F(SolverFailures, APeriodWithoutASolveDoesNotExtendARun) {
  step(SolveOutcome::kFailed);
  step(SolveOutcome::kFailed);
  step(SolveOutcome::kNotRun);
  EXPECT_EQ(supervisor_.lastReason(), SafeReason::kNone);
  EXPECT_EQ(supervisor_.events().solver_failures, 2);
}

TEST(SafetySupervisor, WhatLeavesIsAlwaysFiniteInRangeAndRateLimited) {
  const CommandLimits limits;
  SupervisorSettings settings;
  SafetySupervisor supervisor(settings, limits);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> wild(-50.0, 50.0);
  std::bernoulli_distribution broken(0.2);
  Command previous;
  double t = 0.0;
  for (int k = 0; k < 2000; ++k, t += kPeriod) {
    if (!broken(random)) supervisor.offer(at(t));
    std::optional<Command> request = Command{wild(random), wild(random), wild(random)};
    if (broken(random)) request->steer = kNaN;
    if (broken(random)) request.reset();
    const Command c = supervisor.command(
        t, request, broken(random) ? SolveOutcome::kFailed : SolveOutcome::kSucceeded);
    ASSERT_TRUE(isFinite(c)) << k;
    ASSERT_GE(c.acc, limits.acc_min);
    ASSERT_LE(c.acc, limits.acc_max);
    ASSERT_LE(std::abs(c.steer), limits.steer_max);
    ASSERT_LE(std::abs(c.tv), limits.tv_max);
    if (k > 0) {
      ASSERT_LE(std::abs(c.acc - previous.acc), settings.acc_rate_max * kPeriod + 1e-12);
      ASSERT_LE(std::abs(c.steer - previous.steer), settings.steer_rate_max * kPeriod + 1e-12);
      ASSERT_LE(std::abs(c.tv - previous.tv), settings.tv_rate_max * kPeriod + 1e-12);
    }
    previous = c;
  }
  const SupervisorEvents& e = supervisor.events();
  EXPECT_GT(e.clamped, 0);
  EXPECT_GT(e.rate_limited, 0);
  EXPECT_GT(e.no_command, 0);
  EXPECT_GT(e.stale_commands + e.failure_commands, 0);
}

TEST(SafetySupervisor, RejectsSettingsThatSuperviseNothing) {
  SupervisorSettings settings;
  settings.observation_timeout_s = 0.0;
  test::expectInputError([&] { validateSupervisorSettings(settings, "node.yaml"); },
                         {"node.yaml", 0, "observation_timeout_s", "must be in (0, 10], not 0"});
  settings = {};
  settings.max_solver_failures = 0;
  test::expectInputError([&] { validateSupervisorSettings(settings, "node.yaml"); },
                         {"node.yaml", 0, "max_solver_failures", "must be in [1, 1000], not 0"});
}

}  // namespace
}  // namespace kart
