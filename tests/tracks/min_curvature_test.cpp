#include "tracks/min_curvature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/finite_difference.h"
#include "tests/test_util/numeric_assertions.h"
#include "tests/tracks/track_fixtures.h"

namespace kart {
namespace {

// `n` centre-line points of `track` at uniform arc length, with their left unit normals.
void sampleCentreLine(const Track& track, int n, std::vector<Point2>& centre,
                      std::vector<Point2>& normals) {
  centre.resize(n);
  normals.resize(n);
  for (int i = 0; i < n; ++i) {
    const CurveSample c = track.evaluate(track.length() * i / n);
    centre[i] = {c.x, c.y};
    normals[i] = {-std::sin(c.heading), std::cos(c.heading)};
  }
}

TEST(OffsetCurvature, JacobianMatchesFiniteDifferences) {
  const Track track("stadium", test::stadiumPoints(20.0, 5.0));
  const int n = 60;
  std::vector<Point2> centre, normals;
  sampleCentreLine(track, n, centre, normals);
  std::mt19937 random(3);
  std::uniform_real_distribution<double> offset(-2.0, 2.0);
  Eigen::VectorXd offsets(n);
  for (int i = 0; i < n; ++i) offsets[i] = offset(random);
  const OffsetCurvature analytic = offsetPathCurvature(centre, normals, offsets);
  const Eigen::MatrixXd numeric = centralDifferenceJacobian(
      [&](const Eigen::VectorXd& x) { return offsetPathCurvature(centre, normals, x).kappa; },
      offsets);
  EXPECT_TRUE(test::compareMatrices(Eigen::MatrixXd(analytic.jacobian), numeric,
                                    test::kFiniteDifferenceTolerance));
}

TEST(OffsetCurvature, CircleCurvatureIsInverseRadius) {
  const Track track("circle", test::circlePoints(10.0, 200));
  const int n = 100;
  std::vector<Point2> centre, normals;
  sampleCentreLine(track, n, centre, normals);
  // Offset -1 (to the right, outwards on a counter-clockwise circle): radius 11.
  const OffsetCurvature k = offsetPathCurvature(centre, normals, Eigen::VectorXd::Constant(n, -1));
  for (int i = 0; i < n; ++i) EXPECT_NEAR(k.kappa[i], 1.0 / 11.0, 1e-3);
}

TEST(MinCurvatureLine, OnACircleItIsTheOutermostCircle) {
  // Summed squared curvature of a circle falls with its radius: the optimum hugs the outer
  // (right-hand) bound everywhere.
  const Track track("circle", test::circlePoints(20.0, 400, 3.0, 3.0));
  MinCurvatureSettings settings;
  settings.margin_m = 0.5;
  const MinCurvatureResult result = computeMinCurvatureLine(track, settings);
  EXPECT_TRUE(result.converged);
  for (double s = 0.0; s < track.length(); s += 0.5) {
    EXPECT_NEAR(result.line.lateralOffset(s), -2.5, 1e-4) << "s=" << s;
    EXPECT_NEAR(result.line.headingOffset(s), 0.0, 1e-4);
  }
  EXPECT_LT(result.cost, result.centre_cost);
}

TEST(MinCurvatureLine, StadiumLineStaysInsideAndBendsLess) {
  const Track track("stadium", test::stadiumPoints(40.0, 6.0));
  const MinCurvatureResult result = computeMinCurvatureLine(track, {});
  EXPECT_TRUE(result.converged);
  EXPECT_LT(result.cost, result.centre_cost);
  const std::vector<double>& s = result.line.arcLengths();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double n = result.line.lateralOffset(s[i]);
    EXPECT_GE(n, result.lower[i] - 1e-12);
    EXPECT_LE(n, result.upper[i] + 1e-12);
    EXPECT_NEAR(result.lower[i], -track.widthRight(s[i]) + 1.0, 1e-12);
  }
  EXPECT_LT(result.line.integratedSquaredCurvature(),
            track.centreLine().integratedSquaredCurvature());
}

TEST(ReferenceLine, HeadingOffsetIsTheLinesDirection) {
  // A wavy offset on a circle: e_psi_ref must be the angle between the line's own tangent
  // and the centre line's.
  const Track track("circle", test::circlePoints(30.0, 400, 3.0, 3.0));
  std::vector<double> s, n;
  for (int i = 0; i < 300; ++i) {
    s.push_back(track.length() * i / 300);
    n.push_back(1.5 * std::sin(6.0 * std::numbers::pi * i / 300));
  }
  const ReferenceLine line(track, s, n);
  for (std::size_t i = 1; i + 1 < s.size(); i += 7) {
    const Point2& a = line.path()[i - 1];
    const Point2& b = line.path()[i + 1];
    const double line_heading = std::atan2(b.y - a.y, b.x - a.x);
    EXPECT_NEAR(wrapAngle(line_heading - track.evaluate(s[i]).heading), line.headingOffset(s[i]),
                2e-4);
  }
}

TEST(ReferenceLine, FromPathRecoversOffsets) {
  const Track track("circle", test::circlePoints(30.0, 400, 3.0, 3.0));
  std::vector<double> s, n;
  for (int i = 0; i < 200; ++i) {
    s.push_back(track.length() * i / 200);
    n.push_back(std::cos(4.0 * std::numbers::pi * i / 200));
  }
  const ReferenceLine line(track, s, n);
  const ReferenceLine again = ReferenceLine::fromPath(track, line.path());
  for (double t = 0.0; t < track.length(); t += 0.9) {
    EXPECT_NEAR(again.lateralOffset(t), line.lateralOffset(t), 1e-6);
  }
}

}  // namespace
}  // namespace kart
