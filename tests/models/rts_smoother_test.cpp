// The RTS smoother: it recovers the derivative of a noisy signal better than finite
// differences do, uses rate measurements when given, and follows a ramp exactly.

#include "models/rts_smoother.h"

#include <gtest/gtest.h>

#include <cmath>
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

TEST(RtsSmoother, RefusesMismatchedInput) {
  EXPECT_THROW(smoothSignal({1.0}, {}, 0.05, {}), std::invalid_argument);
  EXPECT_THROW(smoothSignal({1.0, 2.0}, {1.0}, 0.05, {}), std::invalid_argument);
  EXPECT_THROW(smoothSignal({1.0, 2.0}, {}, 0.0, {}), std::invalid_argument);
}

}  // namespace
}  // namespace kart
