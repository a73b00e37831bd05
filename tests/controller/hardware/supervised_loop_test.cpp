// The deployed loop (supervisor + NMPC) against the simulated kart on indoor180: it drives
// like the race does; when the state messages stop, or turn NaN or out of range, the safe
// command follows within two periods and the events are counted; failing solves make the
// safe command after the supervisor's count. (Through ROS: the adapter's own test.)

#include "controller/hardware/supervised_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "controller/hardware/fault_injection.h"
#include "controller/ipopt_solver.h"
#include "controller/rti_solver.h"
#include "models/nominal_model.h"
#include "sim/sim_vehicle.h"
#include "tracks/min_curvature.h"

namespace kart {
namespace {

/// The simulator, with a feed that can freeze (repeat the last observation) or break.
class FaultyFeed final : public VehicleInterface {
 public:
  enum class Fault { kNone, kFrozen, kNaN, kOutOfRange };
  explicit FaultyFeed(sim::SimVehicle& vehicle) : vehicle_(vehicle) {}
  Observation read() override {
    if (fault == Fault::kFrozen) return last_;
    Observation o = vehicle_.read();
    if (fault == Fault::kNaN) o.vy = std::numeric_limits<double>::quiet_NaN();
    if (fault == Fault::kOutOfRange) o.vx = 120.0;
    if (fault == Fault::kNone) last_ = o;
    return o;
  }
  void send(const Command& command) override { vehicle_.send(command); }
  double time() const override { return vehicle_.time(); }
  void waitUntil(double t) override { vehicle_.waitUntil(t); }
  Fault fault = Fault::kNone;

 private:
  sim::SimVehicle& vehicle_;
  Observation last_;
};

struct Rig {
  Rig()
      : track(loadTrack(std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv")),
        line(computeMinCurvatureLine(track).line),
        model(params),
        dynamics(model, track),
        ocp(OcpSettings{}, dynamics, line, params),
        controller(NmpcSettings{}, ocp, solver, params),
        vehicle(params, sim::SimConfig{}, start(track), &track),
        feed(vehicle),
        supervisor(SupervisorSettings{}, commandLimitsOf(params)),
        loop(feed, controller, supervisor, 0.05) {}

  static sim::StartState start(const Track& track) {
    const CurveSample c = track.evaluate(0.0);
    return {{c.x, c.y, c.heading}, 0.0};
  }

  KartParams params;
  Track track;
  ReferenceLine line;
  NominalModel model;
  SpatialDynamics dynamics;
  Ocp ocp;
  bool failing = false;  ///< the solver fails while set
  FaultInjectingSolver solver{
      std::make_unique<RtiOcpSolver>(RtiSolverSettings{}, std::make_unique<IpoptOcpSolver>()),
      [this] { return failing; }};
  NmpcController controller;
  sim::SimVehicle vehicle;
  FaultyFeed feed;
  SafetySupervisor supervisor;
  SupervisedLoop loop;
};

/// Steps the loop from the next tick until `end`; the steps made.
std::vector<LoopStep> runUntil(Rig& rig, double end) {
  std::vector<LoopStep> steps;
  rig.loop.run(end, [&](const LoopStep& s) { steps.push_back(s); });
  return steps;
}

TEST(SupervisedLoop, DrivesTheKartThenBrakesWithinTwoPeriodsOfTheLastStateMessage) {
  Rig rig;
  const std::vector<LoopStep> driving = runUntil(rig, 4.0);
  ASSERT_EQ(driving.size(), 81u);
  for (const LoopStep& s : driving) {
    ASSERT_EQ(s.reason, SafeReason::kNone) << s.time;
    ASSERT_TRUE(isFinite(s.sent));
  }
  ASSERT_EQ(rig.vehicle.status(), sim::SimStatus::kRunning);
  const double speed = rig.vehicle.truth().vx;
  ASSERT_GT(speed, 6.0);  // racing down the first straight

  rig.feed.fault = FaultyFeed::Fault::kFrozen;
  const std::vector<LoopStep> frozen = runUntil(rig, 5.0);
  // The first frozen period still has a fresh observation (one period old); the second not.
  EXPECT_EQ(frozen[0].reason, SafeReason::kNone);
  EXPECT_EQ(frozen[0].verdict, ObservationVerdict::kNotNewer);
  for (std::size_t k = 1; k < frozen.size(); ++k) {
    ASSERT_EQ(frozen[k].reason, SafeReason::kStale) << k;
    ASSERT_NEAR(frozen[k].sent.acc, -3.0, 1e-9);  // 100 m/s^3 reaches it in one period
    ASSERT_EQ(frozen[k].sent.tv, 0.0);
    ASSERT_FALSE(frozen[k].nmpc.has_value());  // the controller never saw stale data
  }
  EXPECT_LT(rig.vehicle.truth().vx, speed - 1.5);  // braking for most of a second
  for (std::size_t k = 2; k < frozen.size(); ++k) {
    ASSERT_EQ(frozen[k].sent.steer, frozen[1].sent.steer);  // the steering held
  }
  EXPECT_EQ(rig.supervisor.events().stale_commands, static_cast<int>(frozen.size()) - 1);

  // The messages back: the controller drives again from the next period.
  rig.feed.fault = FaultyFeed::Fault::kNone;
  const std::vector<LoopStep> back = runUntil(rig, 6.0);
  for (const LoopStep& s : back) ASSERT_EQ(s.reason, SafeReason::kNone) << s.time;
  EXPECT_EQ(rig.vehicle.status(), sim::SimStatus::kRunning);
}

TEST(SupervisedLoop, NaNAndOutOfRangeMessagesAreRejectedAndCounted) {
  Rig rig;
  runUntil(rig, 6.0);
  for (const FaultyFeed::Fault fault : {FaultyFeed::Fault::kNaN, FaultyFeed::Fault::kOutOfRange}) {
    rig.feed.fault = fault;
    const std::vector<LoopStep> broken = runUntil(rig, rig.vehicle.time() + 0.5);
    const ObservationVerdict expected = fault == FaultyFeed::Fault::kNaN
                                            ? ObservationVerdict::kNotFinite
                                            : ObservationVerdict::kOutOfRange;
    for (const LoopStep& s : broken) ASSERT_EQ(s.verdict, expected);
    EXPECT_EQ(broken[0].reason, SafeReason::kNone) << broken[0].time;  // the last good: 1 period
    for (std::size_t k = 1; k < broken.size(); ++k) ASSERT_EQ(broken[k].reason, SafeReason::kStale);
    rig.feed.fault = FaultyFeed::Fault::kNone;
    runUntil(rig, rig.vehicle.time() + 1.0);
  }
  EXPECT_EQ(rig.supervisor.events().not_finite, 10);
  EXPECT_EQ(rig.supervisor.events().out_of_range, 10);
  EXPECT_EQ(rig.vehicle.status(), sim::SimStatus::kRunning);
}

TEST(SupervisedLoop, RepeatedSolverFailuresMakeTheSafeCommand) {
  Rig rig;
  runUntil(rig, 6.0);
  rig.failing = true;
  const std::vector<LoopStep> failing = runUntil(rig, rig.vehicle.time() + 0.5);
  // Two periods on the controller's own fallback (its last plan), then the supervisor's
  // safe command from the third failure on.
  ASSERT_TRUE(failing[0].solver_failed);
  EXPECT_EQ(failing[0].nmpc->source, CommandSource::kFallback);
  EXPECT_EQ(failing[1].reason, SafeReason::kNone);
  for (std::size_t k = 2; k < failing.size(); ++k) {
    ASSERT_EQ(failing[k].reason, SafeReason::kSolverFailures)
        << k << " " << failing[k].solver_failed << " "
        << (failing[k].nmpc ? std::string(toString(failing[k].nmpc->source)) : "-");
    ASSERT_LT(failing[k].sent.acc, 0.0);
  }
  EXPECT_EQ(rig.supervisor.events().solver_failures, static_cast<int>(failing.size()));
}

}  // namespace
}  // namespace kart
