#pragma once
// A closed planar curve parametrised by arc length s in [0, L): the geometry of centre
// lines and reference lines. Position, heading and curvature at any s (wrapping around),
// and projection of world points onto the curve.

#include <vector>

#include "tracks/periodic_spline.h"

namespace kart {

/// A point in the world frame [m].
struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

/// The curve's geometry at one arc length.
struct CurveSample {
  double x = 0.0;          ///< position [m]
  double y = 0.0;          ///< position [m]
  double heading = 0.0;    ///< tangent direction, counter-clockwise from +x [rad]
  double curvature = 0.0;  ///< [1/m], positive for left turns
};

/// A world point projected onto the curve.
struct CurveProjection {
  double s = 0.0;         ///< arc length of the nearest curve point, in [0, L) [m]
  double lateral = 0.0;   ///< signed distance, positive to the left of the curve [m]
  double heading = 0.0;   ///< the curve's tangent direction at s [rad]
  bool converged = true;  ///< false if no Newton search converged (nearest knot returned)
};

/// Closed curve through given points, re-parametrised by arc length. Immutable.
class ClosedCurve {
 public:
  ClosedCurve() = default;
  /// Fits a periodic cubic spline through `points` (the last joins the first; at least 4
  /// distinct consecutive points: callers validate input) and resamples it at uniform arc
  /// length. `spacing` is the knot spacing of the result [m]; 0 keeps the input's count.
  explicit ClosedCurve(const std::vector<Point2>& points, double spacing = 0.0);

  /// Total length L [m].
  double length() const { return length_; }
  /// `s` wrapped into [0, L).
  double wrap(double s) const;
  /// Signed arc length from `from` to `to` along the direction of travel, in [-L/2, L/2).
  double arcDistance(double from, double to) const;

  /// Position, heading and curvature at arc length s (any real s; wraps around).
  CurveSample evaluate(double s) const;
  /// Position at arc length s.
  Point2 position(double s) const;
  /// Curvature at arc length s [1/m].
  double curvature(double s) const;

  /// Nearest point on the whole curve (global search, O(knots)).
  CurveProjection project(Point2 p) const;
  /// Nearest point near `s_hint` (local Newton search, a few spline evaluations); falls back
  /// to the global search if the local one does not converge.
  CurveProjection project(Point2 p, double s_hint) const;

  /// Arc length [m] at which each input point of the constructor lies.
  const std::vector<double>& inputArcLengths() const { return input_arc_lengths_; }
  /// Arc lengths of the knots (uniform spacing L / knots).
  std::vector<double> knotArcLengths() const;
  /// Integral of curvature squared over the lap, by Simpson's rule on the knots [1/m].
  double integratedSquaredCurvature() const;

 private:
  bool localSearch(Point2 p, double s_start, CurveProjection& result) const;

  double length_ = 0.0;
  PeriodicSpline x_;
  PeriodicSpline y_;
  std::vector<Point2> knot_points_;
  std::vector<double> input_arc_lengths_;
};

}  // namespace kart
