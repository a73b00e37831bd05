#include "tracks/closed_curve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "tests/test_util/numeric_assertions.h"
#include "tests/tracks/track_fixtures.h"

namespace kart {
namespace {

std::vector<Point2> circle(double radius, int count, bool clockwise = false) {
  std::vector<Point2> points;
  for (const TrackPoint& p : test::circlePoints(radius, count, 1, 1, clockwise)) {
    points.push_back({p.x, p.y});
  }
  return points;
}

TEST(PeriodicSpline, InterpolatesKnotsAndIsTwiceContinuous) {
  const std::vector<double> knots = {0.0, 0.7, 1.5, 2.0, 3.1};
  const std::vector<double> values = {1.0, -2.0, 0.5, 3.0, 0.0};
  const PeriodicSpline spline(knots, values, 4.0);
  for (std::size_t i = 0; i < knots.size(); ++i) EXPECT_NEAR(spline(knots[i]), values[i], 1e-12);
  EXPECT_NEAR(spline(4.0 + 0.7), -2.0, 1e-12);  // periodic
  for (double t : {0.7, 1.5, 2.0, 3.1, 4.0}) {
    const SplineSample left = spline.evaluate(t - 1e-9);
    const SplineSample right = spline.evaluate(t + 1e-9);
    EXPECT_NEAR(left.value, right.value, 1e-7);
    EXPECT_NEAR(left.first, right.first, 1e-7);
    EXPECT_NEAR(left.second, right.second, 1e-6);
  }
}

TEST(PeriodicSpline, ReproducesASinusoidClosely) {
  const int n = 64;
  std::vector<double> knots(n), values(n);
  for (int i = 0; i < n; ++i) {
    knots[i] = 2.0 * std::numbers::pi * i / n;
    values[i] = std::sin(knots[i]);
  }
  const PeriodicSpline spline(knots, values, 2.0 * std::numbers::pi);
  for (double t = -1.0; t < 7.0; t += 0.01) {
    const SplineSample s = spline.evaluate(t);
    EXPECT_NEAR(s.value, std::sin(t), 1e-6);
    EXPECT_NEAR(s.first, std::cos(t), 1e-4);
    EXPECT_NEAR(s.second, -std::sin(t), 1e-2);
  }
}

TEST(ClosedCurve, CircleLengthAndCurvature) {
  for (double radius : {3.0, 10.0, 250.0}) {
    const ClosedCurve curve(circle(radius, 360));
    EXPECT_TRUE(test::relativelyNear(curve.length(), 2.0 * std::numbers::pi * radius, 1e-4));
    for (double s = 0.0; s < curve.length(); s += curve.length() / 997.0) {
      EXPECT_TRUE(test::relativelyNear(curve.curvature(s), 1.0 / radius, 1e-4)) << "s=" << s;
      const CurveSample sample = curve.evaluate(s);
      EXPECT_TRUE(test::relativelyNear(std::hypot(sample.x, sample.y), radius, 1e-6));
    }
    EXPECT_TRUE(test::relativelyNear(curve.integratedSquaredCurvature(),
                                     2.0 * std::numbers::pi / radius, 1e-4));
  }
}

TEST(ClosedCurve, ClockwiseCircleHasNegativeCurvature) {
  const ClosedCurve curve(circle(5.0, 200, /*clockwise=*/true));
  EXPECT_TRUE(test::relativelyNear(curve.curvature(1.0), -0.2, 1e-4));
}

TEST(ClosedCurve, ArcLengthParametrisationIsUniform) {
  // An ellipse: chord-length parameters are far from arc length; after re-parametrisation
  // the knots sit at uniform arc length, and between knots the parameter is arc length up
  // to the spline's interpolation error (|r'| = 1 + O((h kappa)^2)).
  std::vector<Point2> points;
  for (int i = 0; i < 300; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 300;
    points.push_back({30.0 * std::cos(a), 8.0 * std::sin(a)});
  }
  const ClosedCurve curve(points, 0.5);
  const std::vector<double> knots = curve.knotArcLengths();
  const double h = curve.length() / static_cast<double>(knots.size());
  double worst_knot = 0.0, worst_speed = 0.0;
  for (double s0 : knots) {
    double arc = 0.0;
    Point2 a = curve.position(s0);
    for (int k = 1; k <= 200; ++k) {
      const Point2 b = curve.position(s0 + h * k / 200);
      const double chord = std::hypot(b.x - a.x, b.y - a.y);
      worst_speed = std::max(worst_speed, std::abs(chord / (h / 200) - 1.0));
      arc += chord;
      a = b;
    }
    worst_knot = std::max(worst_knot, std::abs(arc / h - 1.0));
  }
  std::cout << "knot arc-length error " << worst_knot << ", speed error " << worst_speed << "\n";
  EXPECT_LT(worst_knot, 1e-6);
  EXPECT_LT(worst_speed, 1e-3);  // (h kappa_max)^2 / 24 ~ 1e-2 bounds it; far less here
  // Ramanujan's approximation of the ellipse perimeter (error ~1e-7 relative here).
  const double e = std::pow(30.0 - 8.0, 2) / std::pow(30.0 + 8.0, 2);
  const double perimeter =
      std::numbers::pi * (30.0 + 8.0) * (1 + 3 * e / (10 + std::sqrt(4 - 3 * e)));
  EXPECT_TRUE(test::relativelyNear(curve.length(), perimeter, 1e-5));
}

TEST(ClosedCurve, WrapAndArcDistance) {
  const ClosedCurve curve(circle(10.0, 100));
  const double length = curve.length();
  EXPECT_NEAR(curve.wrap(-1.0), length - 1.0, 1e-12);
  EXPECT_NEAR(curve.wrap(length + 2.0), 2.0, 1e-12);
  EXPECT_GE(curve.wrap(-1e-18), 0.0);
  EXPECT_LT(curve.wrap(-1e-18), length);
  EXPECT_NEAR(curve.arcDistance(length - 1.0, 1.0), 2.0, 1e-12);
  EXPECT_NEAR(curve.arcDistance(1.0, length - 1.0), -2.0, 1e-12);
}

TEST(ClosedCurve, ProjectionOfCircleIsExactGeometry) {
  const double radius = 10.0;
  const ClosedCurve curve(circle(radius, 360));
  for (double angle = -3.0; angle < 3.2; angle += 0.05) {
    for (double r : {6.0, 9.5, 10.0, 13.0}) {
      const Point2 p{r * std::cos(angle), r * std::sin(angle)};
      const CurveProjection projection = curve.project(p);
      double expected_s = angle * radius;
      if (expected_s < 0) expected_s += curve.length();
      EXPECT_NEAR(curve.arcDistance(expected_s, projection.s), 0.0, 1e-4);
      EXPECT_NEAR(projection.lateral, radius - r, 1e-5);  // inside the circle is left
    }
  }
}

}  // namespace
}  // namespace kart
