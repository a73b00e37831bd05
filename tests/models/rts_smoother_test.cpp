// The RTS smoother: it recovers the derivative of a noisy signal better than finite
// differences do, uses rate measurements when given, and follows a ramp exactly.

#include "models/rts_smoother.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace kart {
namespace {

double rms(const std::vector<double>& a, const std::vector<double>& b, std::size_t skip) {
  double sum = 0.0;
  for (std::size_t i = skip; i + skip < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum / static_cast<double>(a.size() - 2 * skip));
}

TEST(RtsSmoother, FollowsARampExactlyWithoutNoise) {
  std::vector<double> values;
  for (int k = 0; k < 100; ++k) values.push_back(0.5 + 2.0 * 0.05 * k);
  const SmoothedSignal s = smoothSignal(values, {}, 0.05, SmootherSettings{});
  for (std::size_t k = 5; k < 95; ++k) {
    EXPECT_NEAR(s.rate[k], 2.0, 1e-6);
    EXPECT_NEAR(s.value[k], values[k], 1e-6);
  }
}

TEST(RtsSmoother, EstimatesTheRateOfANoisySineBetterThanDifferences) {
  const double dt = 0.05;
  std::mt19937 random(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<double> values, truth_rate, difference(400, 0.0);
  for (int k = 0; k < 400; ++k) {
    const double t = k * dt;
    values.push_back(std::sin(1.5 * t) + noise(random));
    truth_rate.push_back(1.5 * std::cos(1.5 * t));
  }
  for (int k = 1; k + 1 < 400; ++k) difference[k] = (values[k + 1] - values[k - 1]) / (2 * dt);
  SmootherSettings settings;
  settings.acceleration_noise = 0.5;  // the sine's second derivative is at most 2.25
  const SmoothedSignal s = smoothSignal(values, {}, dt, settings);
  const double smoothed_error = rms(s.rate, truth_rate, 5);
  EXPECT_LT(smoothed_error, 0.5 * rms(difference, truth_rate, 5));
  EXPECT_LT(smoothed_error, 0.08);
  // Rate measurements (as from an IMU) improve it further.
  std::normal_distribution<double> rate_noise(0.0, 0.03);
  std::vector<double> rates;
  for (const double r : truth_rate) rates.push_back(r + rate_noise(random));
  settings.rate_noise = 0.03;
  const SmoothedSignal fused = smoothSignal(values, rates, dt, settings);
  EXPECT_LT(rms(fused.rate, truth_rate, 5), smoothed_error);
}

// The real kart's samples: the 20 Hz loop reads a 100 Hz estimate, so each sample is up to
// 10 ms older than its tick. Smoothed on their own times the rates are as good as on a
// uniform grid; taken as uniform, they are much worse.
TEST(RtsSmoother, UsesUnevenSampleTimes) {
  std::mt19937 random(5);
  std::uniform_int_distribution<int> late(0, 1);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<double> times, values, truth_rate, uniform, uniform_values, uniform_rate;
  for (int k = 0; k < 400; ++k) {
    const double tick = 0.05 * k, t = tick - 0.01 * late(random), e = noise(random);
    times.push_back(t);
    values.push_back(std::sin(3.0 * t) + e);
    truth_rate.push_back(3.0 * std::cos(3.0 * t));
    uniform.push_back(tick);
    uniform_values.push_back(std::sin(3.0 * tick) + e);
    uniform_rate.push_back(3.0 * std::cos(3.0 * tick));
  }
  SmootherSettings settings;
  settings.acceleration_noise = 5.0;
  settings.value_noise = 0.005;
  const double at_times = rms(smoothSignalAt(times, values, {}, settings).rate, truth_rate, 5);
  const double as_uniform = rms(smoothSignal(values, {}, 0.05, settings).rate, truth_rate, 5);
  const double no_jitter =
      rms(smoothSignal(uniform_values, {}, 0.05, settings).rate, uniform_rate, 5);
  EXPECT_LT(at_times, 1.25 * no_jitter);
  EXPECT_GT(as_uniform, 1.5 * at_times);
  // On a uniform grid the two agree.
  const SmoothedSignal a = smoothSignalAt(uniform, values, {}, settings);
  const SmoothedSignal b = smoothSignal(values, {}, 0.05, settings);
  for (std::size_t k = 0; k < values.size(); ++k) EXPECT_NEAR(a.rate[k], b.rate[k], 1e-9);
  EXPECT_THROW(smoothSignalAt({0.0, 0.0}, {1.0, 2.0}, {}, settings), std::invalid_argument);
  EXPECT_THROW(smoothSignalAt({0.0}, {1.0, 2.0}, {}, settings), std::invalid_argument);
  std::printf("rate RMSE: at the sample times %.4f, taken as uniform %.4f, no jitter %.4f\n",
              at_times, as_uniform, no_jitter);
}

TEST(RtsSmoother, RefusesMismatchedInput) {
  EXPECT_THROW(smoothSignal({1.0}, {}, 0.05, {}), std::invalid_argument);
  EXPECT_THROW(smoothSignal({1.0, 2.0}, {1.0}, 0.05, {}), std::invalid_argument);
  EXPECT_THROW(smoothSignal({1.0, 2.0}, {}, 0.0, {}), std::invalid_argument);
}

}  // namespace
}  // namespace kart
