#include "tracks/reference_line.h"

#include <algorithm>
#include <cmath>

namespace kart {

ReferenceLine::ReferenceLine(const Track& track, std::vector<double> s,
                             const std::vector<double>& offsets)
    : s_(std::move(s)), offset_(s_, offsets, track.length()) {
  std::vector<double> heading(s_.size());
  path_.resize(s_.size());
  for (std::size_t i = 0; i < s_.size(); ++i) {
    const CurveSample c = track.evaluate(s_[i]);
    const SplineSample n = offset_.evaluate(s_[i]);
    // P(s) = C(s) + n N(s)  =>  P' = (1 - kappa n) T + n' N.
    heading[i] = std::atan2(n.first, 1.0 - c.curvature * n.value);
    path_[i] = {c.x - n.value * std::sin(c.heading), c.y + n.value * std::cos(c.heading)};
  }
  heading_ = PeriodicSpline(s_, heading, track.length());
}

ReferenceLine ReferenceLine::centreLine(const Track& track) {
  std::vector<double> s = track.centreLine().knotArcLengths();
  return ReferenceLine(track, s, std::vector<double>(s.size(), 0.0));
}

ReferenceLine ReferenceLine::fromPath(const Track& track, const std::vector<Point2>& path) {
  std::vector<std::pair<double, double>> samples;  // (s, n)
  samples.reserve(path.size());
  double hint = track.centreLine().project(path.front()).s;
  for (const Point2& p : path) {
    const CurveProjection projection = track.centreLine().project(p, hint);
    samples.emplace_back(projection.s, projection.lateral);
    hint = projection.s;
  }
  std::sort(samples.begin(), samples.end());
  std::vector<double> s, n;
  for (const auto& [si, ni] : samples) {
    if (!s.empty() && si - s.back() < 1e-6) continue;  // two points onto one centre-line s
    s.push_back(si);
    n.push_back(ni);
  }
  return ReferenceLine(track, s, n);
}

double ReferenceLine::integratedSquaredCurvature() const {
  return ClosedCurve(path_).integratedSquaredCurvature();
}

}  // namespace kart
