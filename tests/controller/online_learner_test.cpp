// Learning in the loop: the learner turns the observations of a drive on a plant that
// differs from the model (more yaw acceleration) into samples of the GP interval models,
// which then predict that plant, and into the rear-grip estimate; over a lap's worth of
// steps neither the learning nor the nodes' neighbour updates allocate.

#include "controller/online_learner.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "tests/controller/learning_drive.h"
#include "tests/test_util/allocation_counter.h"

namespace kart {
namespace {

using test::Drive;

GpControllerSettings learningSettings() {
  GpControllerSettings s;
  s.online.enabled = true;
  return s;
}

TEST(OnlineLearner, TheModelsLearnThePlantTheyDrive) {
  Drive drive;
  GpIntervalModels models(drive.model, learningSettings());
  OnlineLearner learner(models, learningSettings().online);
  double first = 0.0, last = 0.0;
  const int steps = 1200;
  for (int k = 0; k < steps; ++k) {
    const Observation o = drive.step(k);
    const double error = models.predict(drive.input)(1) - drive.plant(drive.input)(1);
    if (k < 4) first += error * error / 4.0;  // before the first sample (the lag)
    if (k >= steps - 200) last += error * error / 200.0;
    learner.step(o, drive.command(k - 1), std::chrono::steady_clock::now());
  }
  EXPECT_NEAR(std::sqrt(first), drive.extra, 1e-9);  // the model file's own error
  EXPECT_LT(std::sqrt(last), 0.5);                   // learnt
  EXPECT_GT(models.pointsAdded(), 50);
  EXPECT_EQ(learner.samplesOffered(), steps - learningSettings().online.lag_steps);
  EXPECT_EQ(learner.samplesDropped(), 0);
}

TEST(OnlineLearner, ItsSamplesTellTheRearGripEstimateHowMuchGripThePlantHas) {
  KartParams worn;  // the rear tyres at 80 % of the kart's
  worn.tyre_rear.d *= 0.8;
  const NominalModel plant(worn);
  Drive drive;
  drive.physics = &plant;
  GpIntervalModels models(drive.model, learningSettings());
  RearGripEstimate estimate(KartParams{}, learningSettings().online.grip);
  NominalModel prior{KartParams{}};  // a grey box's, told the share
  OnlineLearner learner(models, learningSettings().online, &estimate, TargetSmoothing{}, &prior);
  for (int k = 0; k < 1200; ++k) {
    learner.step(drive.step(k), drive.command(k - 1), std::chrono::steady_clock::now());
    EXPECT_EQ(prior.rearGripShare(), estimate.share());
  }
  EXPECT_GT(estimate.samplesCounted(), 50);
  // The causal targets' smoothing and the ellipse (driving at 0.2 m/s^2) keep it near, not on.
  EXPECT_NEAR(estimate.ratio(), 0.8, 0.02);
  EXPECT_LT(prior.rearGripShare(), 0.9);
}

TEST(OnlineLearner, LearningAndTheNeighbourUpdatesAllocateNothing) {
  if (!test::countingAllocations()) GTEST_SKIP() << "no allocation counter under ASan";
  Drive drive;
  const int intervals = 8;
  GpIntervalModels models(drive.model, learningSettings());
  const std::unique_ptr<GpIntervalModelsData> nodes = models.createNodes(intervals);
  RearGripEstimate estimate(KartParams{}, learningSettings().online.grip);
  OnlineLearner learner(models, learningSettings().online, &estimate);
  // The drive first (the plant's model file allocates as it is evaluated), then the loop.
  std::vector<Observation> observations;
  std::vector<AccelerationInput> inputs;
  for (int k = 0; k < 600; ++k) {  // 30 s: a lap
    observations.push_back(drive.step(k));
    inputs.push_back(drive.input);
  }
  OcpTrajectory guess;
  guess.x.assign(intervals + 1, StateVector::Zero());
  guess.u.assign(intervals, InputVector::Zero());
  const auto stepOnce = [&](int k) {
    learner.step(observations[static_cast<std::size_t>(k)], drive.command(k - 1),
                 std::chrono::steady_clock::now());
    const AccelerationInput& input = inputs[static_cast<std::size_t>(k)];
    for (int j = 0; j <= intervals; ++j) {  // the plan: the drive's state, a little on
      for (int i = 0; i < 6; ++i) guess.x[j](kAccelerationInputStates[i]) = input(i);
      guess.x[j](kYawRate) += 0.02 * j;
    }
    models.prepare(guess, *nodes);
    static_cast<void>(models.predict(input));
  };
  for (int k = 0; k < 10; ++k) stepOnce(k);
  const long before = test::heapAllocations();
  for (int k = 10; k < 600; ++k) stepOnce(k);
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_GT(models.pointsAdded(), 20);
  EXPECT_GT(estimate.samplesCounted(), 20);
}

}  // namespace
}  // namespace kart
