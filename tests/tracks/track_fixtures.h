#pragma once
// Small tracks made in code for the tests of tracks/.

#include <cmath>
#include <numbers>
#include <vector>

#include "tracks/track.h"

namespace kart::test {

/// `count` points on a circle of `radius` about the origin, counter-clockwise (or clockwise),
/// starting on +x, with constant widths.
inline std::vector<TrackPoint> circlePoints(double radius, int count, double width_left = 2.0,
                                            double width_right = 2.0, bool clockwise = false) {
  std::vector<TrackPoint> points;
  for (int i = 0; i < count; ++i) {
    const double angle = (clockwise ? -2.0 : 2.0) * std::numbers::pi * i / count;
    points.push_back({radius * std::cos(angle), radius * std::sin(angle), width_right, width_left});
  }
  return points;
}

/// A stadium (two straights of `straight` m joined by half circles of `radius`), sampled
/// every ~`step` m, counter-clockwise, widths 2.5 m: a track with tight U-turns.
inline std::vector<TrackPoint> stadiumPoints(double straight, double radius, double step = 0.5) {
  std::vector<TrackPoint> points;
  const int n_straight = static_cast<int>(straight / step);
  const int n_arc = static_cast<int>(std::numbers::pi * radius / step);
  auto add = [&](double x, double y) { points.push_back({x, y, 2.5, 2.5}); };
  for (int i = 0; i < n_straight; ++i) add(straight * i / n_straight, -radius);
  for (int i = 0; i < n_arc; ++i) {
    const double a = -std::numbers::pi / 2 + std::numbers::pi * i / n_arc;
    add(straight + radius * std::cos(a), radius * std::sin(a));
  }
  for (int i = 0; i < n_straight; ++i) add(straight - straight * i / n_straight, radius);
  for (int i = 0; i < n_arc; ++i) {
    const double a = std::numbers::pi / 2 + std::numbers::pi * i / n_arc;
    add(radius * std::cos(a), radius * std::sin(a));
  }
  return points;
}

}  // namespace kart::test
