#pragma once
// A periodic cubic interpolating spline y(t) with continuous value, slope and curvature,
// the building block of every closed curve of the project (centre lines, reference lines).

#include <vector>

namespace kart {

/// Value and first two derivatives of a spline at one parameter value.
struct SplineSample {
  double value = 0.0;
  double first = 0.0;   ///< dy/dt
  double second = 0.0;  ///< d2y/dt2
};

/// Periodic cubic spline through (t_i, y_i), i = 0..n-1, with period T: y(t + T) = y(t).
/// Knots must increase strictly within [t_0, t_0 + T). Evaluation is O(1) for uniform knots
/// and O(log n) otherwise. Immutable once built.
class PeriodicSpline {
 public:
  PeriodicSpline() = default;
  /// Fits the spline; requires at least 3 knots (an invariant: callers validate input).
  PeriodicSpline(std::vector<double> knots, const std::vector<double>& values, double period);

  /// Value and derivatives at any t (wrapped into the period).
  SplineSample evaluate(double t) const;
  /// Value at t.
  double operator()(double t) const { return evaluate(t).value; }

  /// The period T.
  double period() const { return period_; }
  /// The knots t_i.
  const std::vector<double>& knots() const { return knots_; }

 private:
  /// Segment index and local parameter tau in [0, h_i) for t.
  int locate(double t, double& tau) const;

  std::vector<double> knots_;
  double period_ = 0.0;
  bool uniform_ = false;
  double inverse_step_ = 0.0;
  // Per segment i: y = a + b tau + c tau^2 + d tau^3.
  std::vector<double> a_, b_, c_, d_;
};

}  // namespace kart
