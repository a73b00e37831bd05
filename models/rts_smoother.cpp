#include "models/rts_smoother.h"

#include <Eigen/Dense>
#include <stdexcept>

namespace kart {

SmoothedSignal smoothSignal(const std::vector<double>& values, const std::vector<double>& rates,
                            double dt, const SmootherSettings& s) {
  const std::size_t n = values.size();
  if (n < 2) throw std::invalid_argument("smoother: at least two samples");
  if (!rates.empty() && rates.size() != n) {
    throw std::invalid_argument("smoother: one rate per value, or none");
  }
  if (!(dt > 0.0) || !(s.acceleration_noise > 0.0) || !(s.value_noise > 0.0) ||
      !(s.rate_noise > 0.0)) {
    throw std::invalid_argument("smoother: dt and noise levels must be positive");
  }
  using Vector = Eigen::Vector2d;
  using Matrix = Eigen::Matrix2d;
  Matrix a;
  a << 1.0, dt, 0.0, 1.0;
  // Discrete white-noise acceleration: Q = q [dt^3/3 dt^2/2; dt^2/2 dt].
  const double q = s.acceleration_noise * s.acceleration_noise;
  Matrix process;
  process << q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt * dt / 2.0, q * dt;

  std::vector<Vector> filtered(n), predicted(n);
  std::vector<Matrix> filtered_cov(n), predicted_cov(n);
  Vector x(values[0], rates.empty() ? 0.0 : rates[0]);
  Matrix p = Matrix::Identity() * 1e3;
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) {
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
    const Matrix gain = filtered_cov[k] * a.transpose() * predicted_cov[k + 1].inverse();
    smoothed = filtered[k] + gain * (smoothed - predicted[k + 1]);
    out.value[k] = smoothed(0);
    out.rate[k] = smoothed(1);
  }
  return out;
}

}  // namespace kart
