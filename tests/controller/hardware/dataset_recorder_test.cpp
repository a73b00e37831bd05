// The real kart's data set: observations on the loop's uneven grid become kart collect's
// data set. The targets match the accelerations of a motion computed by hand; gaps, slow
// samples and rejected messages cut the recording into stretches; short ones are dropped.

#include "controller/hardware/dataset_recorder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/input_error.h"
#include "tracks/track.h"

namespace kart {
namespace {

const Track& indoor180() {
  static const Track track = loadTrack(std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv");
  return track;
}

/// A kart along the centre line at 8 m/s with vy = 0.3 sin(2t) and yaw rate 0.5 + 0.2
/// sin(3t); the IMU's ay = dvy/dt + r vx, as the body-frame kinematics say.
Observation at(double t) {
  Observation o;
  o.time = t;
  const CurveSample c = indoor180().evaluate(std::fmod(8.0 * t, indoor180().length()));
  o.x = c.x, o.y = c.y, o.yaw = c.heading;
  o.vx = 8.0;
  o.vy = 0.3 * std::sin(2.0 * t);
  o.yaw_rate = 0.5 + 0.2 * std::sin(3.0 * t);
  o.ay = 0.6 * std::cos(2.0 * t) + o.yaw_rate * o.vx;
  return o;
}

TEST(DatasetRecorder, TargetsAreTheAccelerationsOfTheMotion) {
  DatasetRecorder recorder(indoor180(), 0.05, RecorderSettings{});
  std::mt19937 random(2);
  std::uniform_int_distribution<int> late(0, 1);
  for (int k = 0; k < 200; ++k) {
    // The observation the loop reads at tick k: the 100 Hz estimate's latest.
    recorder.add(at(0.05 * k - 0.01 * late(random)), Command{1.0, 0.02 * k, -0.5});
  }
  const std::vector<DataSample> data = recorder.dataset();
  ASSERT_EQ(data.size(), 200u);
  EXPECT_EQ(recorder.stretches(), 1);
  double dvy_error = 0.0, dyaw_error = 0.0;
  for (std::size_t k = 10; k + 10 < data.size(); ++k) {
    const DataSample& d = data[k];
    dvy_error = std::max(dvy_error, std::abs(d.dvy - 0.6 * std::cos(2.0 * d.time)));
    dyaw_error = std::max(dyaw_error, std::abs(d.dyaw_rate - 0.6 * std::cos(3.0 * d.time)));
    EXPECT_NEAR(d.vy, 0.3 * std::sin(2.0 * d.time), 0.01);
    EXPECT_EQ(d.steer, 0.02 * static_cast<double>(k));
    EXPECT_EQ(d.acc_cmd, 1.0);
    EXPECT_EQ(d.tv, -0.5);
    EXPECT_NEAR(d.e_y, 0.0, 1e-3);
    EXPECT_NEAR(d.s, std::fmod(8.0 * d.time, indoor180().length()), 1e-2);
  }
  // dvy/dt is measured (ay - r vx) as well; d yaw_rate/dt comes from the yaw rate alone.
  EXPECT_LT(dvy_error, 0.02);
  EXPECT_LT(dyaw_error, 0.06);
  EXPECT_EQ(data.front().lap, 1);
}

TEST(DatasetRecorder, CutsAtGapsSlowSamplesAndInterruptionsAndDropsShortStretches) {
  RecorderSettings settings;
  settings.min_stretch_s = 1.0;
  DatasetRecorder recorder(indoor180(), 0.05, settings);
  const Command command{0.5, 0.0, 0.0};
  double t = 0.0;
  const auto drive = [&](int steps) {
    for (int k = 0; k < steps; ++k, t += 0.05) recorder.add(at(t), command);
  };
  drive(40);             // 1.95 s: kept
  t += 0.1;              // a gap of three periods
  drive(40);             // kept
  recorder.interrupt();  // a rejected message
  drive(10);             // 0.45 s: dropped
  Observation slow = at(t);
  slow.vx = 0.5;  // standing
  recorder.add(slow, command);
  t += 0.05;
  drive(30);  // kept
  EXPECT_EQ(recorder.stretches(), 4);
  EXPECT_EQ(recorder.samples(), 120);
  const std::vector<DataSample> data = recorder.dataset();
  EXPECT_EQ(data.size(), 110u);
  for (const DataSample& d : data) EXPECT_TRUE(std::isfinite(d.dvy) && std::isfinite(d.dyaw_rate));
}

TEST(DatasetRecorder, OfferedStepsAddRepeatsKeepAndRejectionsCut) {
  DatasetRecorder recorder(indoor180(), 0.05, RecorderSettings{});
  const Command command{0.5, 0.0, 0.0};
  recorder.offer(ObservationVerdict::kAccepted, at(0.0), command);
  recorder.offer(ObservationVerdict::kNotNewer, at(0.0), command);  // a repeat: no cut
  recorder.offer(ObservationVerdict::kAccepted, at(0.05), command);
  EXPECT_EQ(recorder.stretches(), 1);
  EXPECT_EQ(recorder.samples(), 2);
  recorder.offer(ObservationVerdict::kNotFinite, std::nullopt, command);
  recorder.offer(ObservationVerdict::kAccepted, at(0.1), command);
  EXPECT_EQ(recorder.stretches(), 2);
  recorder.offer(ObservationVerdict::kAccepted, at(0.15), std::nullopt);  // no command known
  recorder.offer(ObservationVerdict::kAccepted, at(0.2), command);
  EXPECT_EQ(recorder.stretches(), 3);
  EXPECT_EQ(recorder.samples(), 4);
}

TEST(DatasetRecorder, RefusesBadSettings) {
  RecorderSettings settings;
  settings.max_gap_periods = 0.0;
  EXPECT_THROW(validateRecorderSettings(settings, "node.yaml"), InputError);
  settings = RecorderSettings{};
  settings.targets.yaw_rate_smoother.value_noise = -1.0;
  try {
    validateRecorderSettings(settings, "node.yaml");
    FAIL() << "accepted a negative noise";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("yaw_rate_smoother.value_noise"), std::string::npos);
  }
  EXPECT_THROW(DatasetRecorder(indoor180(), 0.0, RecorderSettings{}), InputError);
}

}  // namespace
}  // namespace kart
