// The causal target pipeline against the offline one on the same lap-like log: the
// fixed-lag smoother's estimate lags by exactly its lag, equals the filter at lag 0, comes
// closer to the offline RTS smoother as the lag grows (and within a bound at the default
// lag), and the estimator pairs each sample with the commands in force at its own time.

#include "models/causal_targets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "models/online_gp.h"

namespace kart {
namespace {

/// A lap-like log at 20 Hz: vy and yaw rate of a kart weaving through turns, with sensor
/// noise, and the IMU's ay consistent with them.
struct Log {
  SampledSignals signals;
  std::vector<double> true_dvy, true_dyaw;
  std::vector<double> steer;
};

Log weavingLap(unsigned seed) {
  Log log;
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double dt = 0.05;
  for (int k = 0; k < 600; ++k) {  // 30 s
    const double t = k * dt;
    const double vx = 9.0 + std::sin(0.3 * t);
    const double r = 1.2 * std::sin(0.9 * t) + 0.3 * std::sin(2.3 * t);
    const double dr = 1.08 * std::cos(0.9 * t) + 0.69 * std::cos(2.3 * t);
    const double vy = 0.25 * std::sin(0.9 * t + 0.4);
    const double dvy = 0.225 * std::cos(0.9 * t + 0.4);
    const double ay = dvy + r * vx;  // the IMU: dvy/dt + r vx
    log.signals.push(t, vx, vy + 0.01 * noise(random), r + 0.005 * noise(random),
                     ay + 0.2 * noise(random));
    log.true_dvy.push_back(dvy);
    log.true_dyaw.push_back(dr);
    log.steer.push_back(0.1 * std::sin(0.9 * t));
  }
  return log;
}

double rmsOver(const std::vector<double>& a, const std::vector<double>& b, std::size_t from,
               std::size_t to) {
  double sum = 0.0;
  for (std::size_t k = from; k < to; ++k) sum += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(sum / static_cast<double>(to - from));
}

/// The causal estimates of the yaw rate's rate at `lag`, sample k's at index k.
std::vector<double> causalYawRates(const Log& log, int lag, const SmootherSettings& s) {
  FixedLagSmoother smoother(s, lag);
  std::vector<double> rate(log.signals.size(), 0.0);
  for (std::size_t k = 0; k < log.signals.size(); ++k) {
    smoother.push(log.signals.time[k], log.signals.yaw_rate[k]);
    if (!smoother.ready()) continue;
    const FixedLagSmoother::Estimate e = smoother.estimate();
    EXPECT_DOUBLE_EQ(e.time, log.signals.time[k - static_cast<std::size_t>(lag)]);
    rate[k - static_cast<std::size_t>(lag)] = e.rate;
  }
  return rate;
}

TEST(FixedLagSmoother, ApproachesTheOfflineSmootherAsItsLagGrows) {
  const Log log = weavingLap(1);
  const TargetSmoothing smoothing;
  const SmootherSettings& s = smoothing.yaw_rate_smoother;
  const SmoothedSignal offline = smoothSignal(log.signals.yaw_rate, {}, 0.05, s);
  const std::size_t from = 40, to = log.signals.size() - 40;  // both settled
  double last = 1e9;
  for (const int lag : {0, 2, 4, 8, 16}) {
    const double gap = rmsOver(causalYawRates(log, lag, s), offline.rate, from, to);
    EXPECT_LT(gap, last) << "lag " << lag;
    last = gap;
  }
  EXPECT_LT(last, 1e-3);  // 0.8 s: the offline smoother's own
  // The default lag's estimate: within a fifth of the signal's RMS rate (1.5 rad/s^2) of the
  // offline smoother's, and about as close to the truth.
  const int lag = OnlineGpSettings{}.lag_steps;
  const std::vector<double> causal = causalYawRates(log, lag, s);
  EXPECT_LT(rmsOver(causal, offline.rate, from, to), 0.3);
  EXPECT_LT(rmsOver(causal, log.true_dyaw, from, to),
            1.5 * rmsOver(offline.rate, log.true_dyaw, from, to));
}

TEST(FixedLagSmoother, AtLagZeroIsTheFilterAndRefusesTimeGoingBack) {
  const SmootherSettings s;
  FixedLagSmoother smoother(s, 0);
  smoother.push(0.0, 1.0);
  ASSERT_TRUE(smoother.ready());
  EXPECT_DOUBLE_EQ(smoother.estimate().value, 1.0);  // the first measurement, unsmoothed
  EXPECT_THROW(smoother.push(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(FixedLagSmoother(s, -1), std::invalid_argument);
  FixedLagSmoother lagged(s, 3);
  lagged.push(0.0, 0.0);
  EXPECT_FALSE(lagged.ready());
  EXPECT_THROW(static_cast<void>(lagged.estimate()), std::logic_error);
}

TEST(CausalTargetEstimator, PairsEachSampleWithItsOwnCommandsAndTracksTheTargets) {
  const Log log = weavingLap(2);
  const int lag = 4;
  CausalTargetEstimator estimator(TargetSmoothing{}, lag);
  const SmoothedTargets offline = smoothTargets(log.signals, 0.05, TargetSmoothing{});
  std::vector<double> dvy(log.signals.size(), 0.0), offline_dvy = offline.vy.rate;
  for (std::size_t k = 0; k < log.signals.size(); ++k) {
    const SampledSignals& m = log.signals;
    const bool ready =
        estimator.push(m.time[k], m.vx[k], m.vy[k], m.yaw_rate[k], m.ay[k], 0.5, log.steer[k], 0.0);
    EXPECT_EQ(ready, k >= static_cast<std::size_t>(lag));
    if (!ready) continue;
    const GpSample& sample = estimator.sample();
    const std::size_t then = k - static_cast<std::size_t>(lag);
    EXPECT_DOUBLE_EQ(sample.time, m.time[then]);
    EXPECT_DOUBLE_EQ(sample.input(kInputVx), m.vx[then]);
    EXPECT_DOUBLE_EQ(sample.input(kInputSteer), log.steer[then]);
    dvy[then] = sample.target(0);
  }
  const std::size_t from = 40, to = log.signals.size() - 40;
  EXPECT_LT(rmsOver(dvy, offline_dvy, from, to), 0.15);  // m/s^2, on a signal of 0.16 RMS
  EXPECT_LT(rmsOver(dvy, log.true_dvy, from, to), 0.2);
  // A measurement that is not finite starts a new stretch.
  EXPECT_FALSE(estimator.push(40.0, std::nan(""), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0));
  EXPECT_FALSE(estimator.push(40.05, 9.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0));
  // The same measurement twice is ignored; a clock that goes back starts a new stretch.
  for (int k = 1; k <= lag; ++k) {
    EXPECT_EQ(estimator.push(40.05 + 0.05 * k, 9.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), k == lag);
  }
  const double last = 40.05 + 0.05 * lag;
  EXPECT_FALSE(estimator.push(last, 9.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(estimator.sample().time, 40.05);
  EXPECT_FALSE(estimator.push(10.0, 9.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0));
  EXPECT_FALSE(estimator.push(10.05, 9.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0));
}

}  // namespace
}  // namespace kart
