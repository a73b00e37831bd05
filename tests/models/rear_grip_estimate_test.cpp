// The online rear-grip estimate: the rear force it reads from the accelerations against the
// model's own, and its share on plants whose rear tyres are weaker, stronger or unloaded.

#include "models/rear_grip_estimate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "common/input_error.h"

namespace kart {
namespace {

/// Samples of a kart cornering both ways at 4-10 m/s with rear slip angles up to 0.25 rad,
/// with the targets a NominalModel on `plant` gives.
std::vector<GpSample> corneringSamples(const KartParams& plant, int count, unsigned seed = 3) {
  const NominalModel model(plant);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<GpSample> samples;
  for (int i = 0; i < count; ++i) {
    GpSample sample;
    sample.time = 0.05 * i;
    const double vx = 7.0 + 3.0 * unit(random);
    const double r = 1.2 * unit(random);
    const double rear_slip = 0.25 * unit(random);  // [rad], of the axle's centre
    const double vy = plant.chassis.cog_to_rear_m * r - vx * std::tan(rear_slip);
    sample.input << vx, vy, r, 1.5 * unit(random), 0.4 * unit(random), 0.8 * unit(random);
    sample.target = model.evaluate(sample.input);
    samples.push_back(sample);
  }
  return samples;
}

KartParams withRearGrip(double scale) {
  KartParams params;
  params.tyre_rear.d *= scale;
  return params;
}

TEST(RearGripEstimate, ReadsTheModelsOwnRearForceFromItsAccelerations) {
  const KartParams params;
  const NominalModel model(params);
  const RearGripEstimate estimate(params, {});
  for (const GpSample& sample : corneringSamples(params, 50)) {
    EXPECT_NEAR(estimate.measuredRearForce(sample), model.rearLateralAcceleration(sample.input),
                1e-9)
        << sample.input.transpose();
  }
}

TEST(RearGripEstimate, FindsTheShareOfAWeakerRearTyre) {
  // Straight ahead without torque vectoring the rear carries no side force: nothing counts.
  RearGripEstimate estimate(KartParams{}, {});
  GpSample straight;
  straight.input << 8.0, 0.0, 0.0, 1.0, 0.0, 0.0;
  straight.target.setZero();
  for (int i = 0; i < 100; ++i) estimate.offer(straight);
  EXPECT_EQ(estimate.samplesCounted(), 0);
  EXPECT_EQ(estimate.share(), 1.0);
  // Rear tyres at 80 %: the ratio goes there within a few memories (the prior forgotten),
  // and the share is the ratio beyond the tolerance.
  const double tolerance = RearGripEstimateSettings{}.tolerance;
  ASSERT_GT(tolerance, 0.0);
  const std::vector<GpSample> samples = corneringSamples(withRearGrip(0.8), 600);
  for (const GpSample& sample : samples) estimate.offer(sample);
  EXPECT_GT(estimate.samplesCounted(), 300);
  EXPECT_NEAR(estimate.ratio(), 0.8, 0.01);
  EXPECT_NEAR(estimate.share(), estimate.ratio() / (1.0 - tolerance), 1e-12);
  // Rear tyres back at 100 %: it follows.
  for (const GpSample& sample : corneringSamples(KartParams{}, 600)) estimate.offer(sample);
  EXPECT_NEAR(estimate.ratio(), 1.0, 0.01);
  EXPECT_EQ(estimate.share(), 1.0);
  // Within the tolerance: all of the grip.
  RearGripEstimate close(KartParams{}, {});
  for (const GpSample& sample : corneringSamples(withRearGrip(0.97), 600)) close.offer(sample);
  EXPECT_NEAR(close.ratio(), 0.97, 0.01);
  EXPECT_EQ(close.share(), 1.0);
}

TEST(RearGripEstimate, StaysWithinItsBoundsAndIgnoresWhatIsNotFinite) {
  RearGripEstimateSettings settings;
  settings.min_share = 0.6;
  settings.tolerance = 0.0;
  RearGripEstimate stronger(KartParams{}, settings);
  for (const GpSample& sample : corneringSamples(withRearGrip(1.3), 400)) stronger.offer(sample);
  EXPECT_EQ(stronger.share(), 1.0);  // never more than the kart's parameters
  RearGripEstimate weaker(KartParams{}, settings);
  for (const GpSample& sample : corneringSamples(withRearGrip(0.3), 400)) weaker.offer(sample);
  EXPECT_EQ(weaker.share(), 0.6);
  GpSample broken = corneringSamples(KartParams{}, 1).front();
  broken.target(1) = std::numeric_limits<double>::quiet_NaN();
  const long counted = weaker.samplesCounted();
  weaker.offer(broken);
  EXPECT_EQ(weaker.samplesCounted(), counted);
  EXPECT_EQ(weaker.share(), 0.6);
  // Memory 0: no estimate.
  settings.memory = 0;
  RearGripEstimate off(KartParams{}, settings);
  for (const GpSample& sample : corneringSamples(withRearGrip(0.5), 100)) off.offer(sample);
  EXPECT_EQ(off.share(), 1.0);
  EXPECT_EQ(off.samplesCounted(), 0);
}

TEST(RearGripEstimate, RefusesSettingsOutOfRangeNamingTheField) {
  RearGripEstimateSettings settings;
  settings.min_share = 0.0;
  try {
    const RearGripEstimate estimate(KartParams{}, settings, "race.yaml");
    FAIL() << "min_share 0 accepted, share " << estimate.share();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "race.yaml");
    EXPECT_EQ(e.field(), "min_share");
  }
  settings.min_share = 0.5;
  settings.memory = -1;
  EXPECT_THROW(RearGripEstimate(KartParams{}, settings), InputError);
}

}  // namespace
}  // namespace kart
