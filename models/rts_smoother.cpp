#include "models/rts_smoother.h"

#include <Eigen/Dense>
#include <stdexcept>

namespace kart {

namespace {

using Vector = Eigen::Vector2d;
using Matrix = Eigen::Matrix2d;

/// The transition over a step of `dt`.
Matrix transition(double dt) {
  Matrix a;
  a << 1.0, dt, 0.0, 1.0;
  return a;
}

/// The smoother on steps[k-1] = t_k - t_{k-1} (n - 1 of them).
SmoothedSignal smooth(const std::vector<double>& values, const std::vector<double>& rates,
                      const std::vector<double>& steps, const SmootherSettings& s) {
  const std::size_t n = values.size();
  if (n < 2) throw std::invalid_argument("smoother: at least two samples");
  if (!rates.empty() && rates.size() != n) {
    throw std::invalid_argument("smoother: one rate per value, or none");
  }
  for (const double dt : steps) {
    if (!(dt > 0.0)) throw std::invalid_argument("smoother: time steps must be positive");
  }
  if (!(s.acceleration_noise > 0.0) || !(s.value_noise > 0.0) || !(s.rate_noise > 0.0)) {
    throw std::invalid_argument("smoother: noise levels must be positive");
  }
  const double q = s.acceleration_noise * s.acceleration_noise;
  std::vector<Vector> filtered(n), predicted(n);
  std::vector<Matrix> filtered_cov(n), predicted_cov(n);
  Vector x(values[0], rates.empty() ? 0.0 : rates[0]);
  Matrix p = Matrix::Identity() * 1e3;
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) {
      const double dt = steps[k - 1];
      const Matrix a = transition(dt);
      // Discrete white-noise acceleration: Q = q [dt^3/3 dt^2/2; dt^2/2 dt].
      Matrix process;
      process << q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt * dt / 2.0, q * dt;
      x = a * x;
      p = a * p * a.transpose() + process;
    }
    predicted[k] = x;
    predicted_cov[k] = p;
    // Update with q (and dq/dt).
    if (rates.empty()) {
      const double innovation = values[k] - x(0);
      const double variance = p(0, 0) + s.value_noise * s.value_noise;
      const Vector gain = p.col(0) / variance;
      x += gain * innovation;
      p -= gain * p.row(0);
    } else {
      const Vector innovation(values[k] - x(0), rates[k] - x(1));
      Matrix r = Matrix::Zero();
      r(0, 0) = s.value_noise * s.value_noise;
      r(1, 1) = s.rate_noise * s.rate_noise;
      const Matrix gain = p * (p + r).inverse();
      x += gain * innovation;
      p = (Matrix::Identity() - gain) * p;
    }
    p = 0.5 * (p + p.transpose());
    filtered[k] = x;
    filtered_cov[k] = p;
  }
  // Backward pass.
  SmoothedSignal out{std::vector<double>(n), std::vector<double>(n)};
  Vector smoothed = filtered[n - 1];
  out.value[n - 1] = smoothed(0);
  out.rate[n - 1] = smoothed(1);
  for (std::size_t k = n - 1; k-- > 0;) {
    const Matrix gain =
        filtered_cov[k] * transition(steps[k]).transpose() * predicted_cov[k + 1].inverse();
    smoothed = filtered[k] + gain * (smoothed - predicted[k + 1]);
    out.value[k] = smoothed(0);
    out.rate[k] = smoothed(1);
  }
  return out;
}

}  // namespace

SmoothedSignal smoothSignal(const std::vector<double>& values, const std::vector<double>& rates,
                            double dt, const SmootherSettings& settings) {
  if (!(dt > 0.0)) throw std::invalid_argument("smoother: dt must be positive");
  const std::vector<double> steps(values.empty() ? 0 : values.size() - 1, dt);
  return smooth(values, rates, steps, settings);
}

SmoothedSignal smoothSignalAt(const std::vector<double>& times, const std::vector<double>& values,
                              const std::vector<double>& rates, const SmootherSettings& settings) {
  if (times.size() != values.size()) {
    throw std::invalid_argument("smoother: one time per value");
  }
  std::vector<double> steps;
  for (std::size_t k = 1; k < times.size(); ++k) steps.push_back(times[k] - times[k - 1]);
  return smooth(values, rates, steps, settings);
}

}  // namespace kart
