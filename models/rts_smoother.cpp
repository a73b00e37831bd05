#include "models/rts_smoother.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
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

void checkSettings(const SmootherSettings& s) {
  if (!(s.acceleration_noise > 0.0) || !(s.value_noise > 0.0) || !(s.rate_noise > 0.0)) {
    throw std::invalid_argument("smoother: noise levels must be positive");
  }
}

/// The filter's prediction over `dt`: x, p in place.
void predict(Vector& x, Matrix& p, double dt, const SmootherSettings& s) {
  const double q = s.acceleration_noise * s.acceleration_noise;
  const Matrix a = transition(dt);
  // Discrete white-noise acceleration: Q = q [dt^3/3 dt^2/2; dt^2/2 dt].
  Matrix process;
  process << q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt * dt / 2.0, q * dt;
  x = a * x;
  p = a * p * a.transpose() + process;
}

/// The filter's update with a measured value (and, if `rate` is finite, rate): x, p in place.
void update(Vector& x, Matrix& p, double value, double rate, const SmootherSettings& s) {
  if (!std::isfinite(rate)) {
    const double innovation = value - x(0);
    const double variance = p(0, 0) + s.value_noise * s.value_noise;
    const Vector gain = p.col(0) / variance;
    x += gain * innovation;
    p -= gain * p.row(0);
  } else {
    const Vector innovation(value - x(0), rate - x(1));
    Matrix r = Matrix::Zero();
    r(0, 0) = s.value_noise * s.value_noise;
    r(1, 1) = s.rate_noise * s.rate_noise;
    const Matrix gain = p * (p + r).inverse();
    x += gain * innovation;
    p = (Matrix::Identity() - gain) * p;
  }
  p = 0.5 * (p + p.transpose());
}

/// The RTS step back from the smoothed estimate at the next sample to this one: the filtered
/// x, p here, the prediction to the next sample over `dt` (x, p) and the next one's smoothed x.
Vector smoothBack(const Vector& filtered, const Matrix& filtered_cov, const Vector& predicted_next,
                  const Matrix& predicted_cov_next, const Vector& smoothed_next, double dt) {
  const Matrix gain = filtered_cov * transition(dt).transpose() * predicted_cov_next.inverse();
  return filtered + gain * (smoothed_next - predicted_next);
}

/// The first estimate's covariance: nothing known.
const Matrix kPriorCovariance = Matrix::Identity() * 1e3;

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
  checkSettings(s);
  std::vector<Vector> filtered(n), predicted(n);
  std::vector<Matrix> filtered_cov(n), predicted_cov(n);
  Vector x(values[0], rates.empty() ? 0.0 : rates[0]);
  Matrix p = kPriorCovariance;
  const double no_rate = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) predict(x, p, steps[k - 1], s);
    predicted[k] = x;
    predicted_cov[k] = p;
    update(x, p, values[k], rates.empty() ? no_rate : rates[k], s);
    filtered[k] = x;
    filtered_cov[k] = p;
  }
  // Backward pass.
  SmoothedSignal out{std::vector<double>(n), std::vector<double>(n)};
  Vector smoothed = filtered[n - 1];
  out.value[n - 1] = smoothed(0);
  out.rate[n - 1] = smoothed(1);
  for (std::size_t k = n - 1; k-- > 0;) {
    smoothed = smoothBack(filtered[k], filtered_cov[k], predicted[k + 1], predicted_cov[k + 1],
                          smoothed, steps[k]);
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

FixedLagSmoother::FixedLagSmoother(const SmootherSettings& settings, int lag)
    : settings_(settings), window_(static_cast<std::size_t>(std::max(lag, 0)) + 1) {
  if (lag < 0) throw std::invalid_argument("fixed-lag smoother: the lag must be >= 0");
  checkSettings(settings_);
}

void FixedLagSmoother::reset() { count_ = 0; }

void FixedLagSmoother::push(double t, double value, double rate) {
  Entry& entry = window_[count_ % window_.size()];
  if (count_ == 0) {
    x_ = Vector(value, std::isfinite(rate) ? rate : 0.0);
    p_ = kPriorCovariance;
  } else {
    const Entry& last = window_[(count_ - 1) % window_.size()];
    if (!(t > last.time)) throw std::invalid_argument("fixed-lag smoother: times must increase");
    predict(x_, p_, t - last.time, settings_);
  }
  entry.time = t;
  entry.predicted = x_;
  entry.predicted_cov = p_;
  update(x_, p_, value, rate, settings_);
  entry.filtered = x_;
  entry.filtered_cov = p_;
  ++count_;
}

bool FixedLagSmoother::ready() const { return count_ >= window_.size(); }

FixedLagSmoother::Estimate FixedLagSmoother::estimate() const {
  if (!ready()) throw std::logic_error("fixed-lag smoother: fewer samples than the lag");
  // RTS over the window, from the newest sample's filtered estimate back to the oldest.
  const std::size_t n = window_.size();
  const auto at = [&](std::size_t back) -> const Entry& {
    return window_[(count_ - 1 - back) % n];
  };
  Vector smoothed = at(0).filtered;
  for (std::size_t back = 1; back < n; ++back) {
    const Entry& here = at(back);
    const Entry& next = at(back - 1);
    smoothed = smoothBack(here.filtered, here.filtered_cov, next.predicted, next.predicted_cov,
                          smoothed, next.time - here.time);
  }
  return {at(n - 1).time, smoothed(0), smoothed(1)};
}

}  // namespace kart
