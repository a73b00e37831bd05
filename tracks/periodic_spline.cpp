#include "tracks/periodic_spline.h"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

namespace kart {

PeriodicSpline::PeriodicSpline(std::vector<double> knots, const std::vector<double>& values,
                               double period)
    : knots_(std::move(knots)), period_(period) {
  const int n = static_cast<int>(knots_.size());
  if (n < 3 || values.size() != knots_.size() || !(period > 0.0)) {
    throw std::invalid_argument("PeriodicSpline: needs >= 3 knots, matching values, period > 0");
  }
  auto step = [&](int i) {
    return i + 1 < n ? knots_[i + 1] - knots_[i] : knots_[0] + period_ - knots_[i];
  };
  double min_step = step(0);
  double max_step = step(0);
  for (int i = 0; i < n; ++i) {
    const double h = step(i);
    if (!(h > 0.0)) throw std::invalid_argument("PeriodicSpline: knots must increase");
    min_step = std::min(min_step, h);
    max_step = std::max(max_step, h);
  }
  uniform_ = (max_step - min_step) <= 1e-12 * max_step;
  inverse_step_ = n / period_;

  // Second derivatives M_i from the cyclic tridiagonal system
  // h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (slope_i - slope_{i-1}).
  Eigen::SparseMatrix<double> system(n, n);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(3 * static_cast<std::size_t>(n));
  Eigen::VectorXd rhs(n);
  for (int i = 0; i < n; ++i) {
    const int prev = (i + n - 1) % n;
    const int next = (i + 1) % n;
    const double h_prev = step(prev);
    const double h = step(i);
    entries.emplace_back(i, prev, h_prev);
    entries.emplace_back(i, i, 2.0 * (h_prev + h));
    entries.emplace_back(i, next, h);
    rhs[i] = 6.0 * ((values[next] - values[i]) / h - (values[i] - values[prev]) / h_prev);
  }
  system.setFromTriplets(entries.begin(), entries.end());  // duplicates (n = 3) are summed
  Eigen::SparseLU<Eigen::SparseMatrix<double>> solver;
  solver.compute(system);
  if (solver.info() != Eigen::Success) throw std::runtime_error("PeriodicSpline: singular");
  const Eigen::VectorXd m = solver.solve(rhs);

  a_.resize(n);
  b_.resize(n);
  c_.resize(n);
  d_.resize(n);
  for (int i = 0; i < n; ++i) {
    const int next = (i + 1) % n;
    const double h = step(i);
    a_[i] = values[i];
    b_[i] = (values[next] - values[i]) / h - h * (2.0 * m[i] + m[next]) / 6.0;
    c_[i] = 0.5 * m[i];
    d_[i] = (m[next] - m[i]) / (6.0 * h);
  }
}

int PeriodicSpline::locate(double t, double& tau) const {
  const int n = static_cast<int>(knots_.size());
  double u = std::fmod(t - knots_[0], period_);
  if (u < 0.0) u += period_;
  int i;
  if (uniform_) {
    i = std::min(static_cast<int>(u * inverse_step_), n - 1);
  } else {
    const double target = knots_[0] + u;
    i = static_cast<int>(std::upper_bound(knots_.begin(), knots_.end(), target) - knots_.begin()) -
        1;
    i = std::clamp(i, 0, n - 1);
  }
  tau = u - (knots_[i] - knots_[0]);
  return i;
}

SplineSample PeriodicSpline::evaluate(double t) const {
  assert(!knots_.empty());
  double tau;
  const int i = locate(t, tau);
  SplineSample sample;
  sample.value = a_[i] + tau * (b_[i] + tau * (c_[i] + tau * d_[i]));
  sample.first = b_[i] + tau * (2.0 * c_[i] + 3.0 * tau * d_[i]);
  sample.second = 2.0 * c_[i] + 6.0 * tau * d_[i];
  return sample;
}

}  // namespace kart
