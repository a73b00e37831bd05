#include "tracks/closed_curve.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace kart {
namespace {

// Five-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 5> kGaussNodes = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                               0.5384693101056831, 0.9061798459386640};
constexpr std::array<double, 5> kGaussWeights = {0.2369268850561891, 0.4786286704993665,
                                                 0.5688888888888889, 0.4786286704993665,
                                                 0.2369268850561891};

double speed(const PeriodicSpline& x, const PeriodicSpline& y, double t) {
  return std::hypot(x.evaluate(t).first, y.evaluate(t).first);
}

// Arc length of the parametric spline (x(t), y(t)) between t0 and t1 within one segment.
double segmentArcLength(const PeriodicSpline& x, const PeriodicSpline& y, double t0, double t1) {
  const double half = 0.5 * (t1 - t0);
  const double mid = 0.5 * (t1 + t0);
  double sum = 0.0;
  for (std::size_t k = 0; k < kGaussNodes.size(); ++k) {
    sum += kGaussWeights[k] * speed(x, y, mid + half * kGaussNodes[k]);
  }
  return sum * half;
}

// One pass of arc-length re-parametrisation: a spline through `points` at parameters
// `params` (period `period`); returns `count` points at uniform arc length, the total
// length, and the arc length at each input point.
struct Resampled {
  std::vector<Point2> points;
  double length = 0.0;
  std::vector<double> input_arc_lengths;
};

Resampled resampleByArcLength(const std::vector<Point2>& points, const std::vector<double>& params,
                              double period, int count) {
  const std::size_t n = points.size();
  std::vector<double> xs(n), ys(n);
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = points[i].x;
    ys[i] = points[i].y;
  }
  const PeriodicSpline x(params, xs, period);
  const PeriodicSpline y(params, ys, period);

  Resampled out;
  out.input_arc_lengths.resize(n);
  std::vector<double> cumulative(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double t1 = i + 1 < n ? params[i + 1] : params[0] + period;
    out.input_arc_lengths[i] = cumulative[i];
    cumulative[i + 1] = cumulative[i] + segmentArcLength(x, y, params[i], t1);
  }
  out.length = cumulative[n];

  out.points.resize(static_cast<std::size_t>(count));
  std::size_t segment = 0;
  for (int j = 0; j < count; ++j) {
    const double target = out.length * j / count;
    while (segment + 1 < n && cumulative[segment + 1] <= target) ++segment;
    const double t0 = params[segment];
    const double t1 = segment + 1 < n ? params[segment + 1] : params[0] + period;
    // Newton on F(t) = arc(t0, t) - (target - cumulative[segment]), F' = speed(t).
    const double want = target - cumulative[segment];
    const double seg_len = cumulative[segment + 1] - cumulative[segment];
    double t = t0 + (t1 - t0) * (seg_len > 0.0 ? want / seg_len : 0.0);
    for (int iteration = 0; iteration < 20; ++iteration) {
      const double residual = segmentArcLength(x, y, t0, t) - want;
      const double step = residual / std::max(speed(x, y, t), 1e-12);
      t = std::clamp(t - step, t0, t1);
      if (std::abs(step) < 1e-13 * std::max(1.0, std::abs(t))) break;
    }
    out.points[static_cast<std::size_t>(j)] = {x(t), y(t)};
  }
  return out;
}

}  // namespace

ClosedCurve::ClosedCurve(const std::vector<Point2>& points, double spacing) {
  const std::size_t n = points.size();
  // Pass 1: chord-length parameters.
  std::vector<double> params(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    params[i] =
        params[i - 1] + std::hypot(points[i].x - points[i - 1].x, points[i].y - points[i - 1].y);
  }
  const double chord_period =
      params[n - 1] + std::hypot(points[0].x - points[n - 1].x, points[0].y - points[n - 1].y);
  const int count = spacing > 0.0
                        ? std::max(4, static_cast<int>(std::lround(chord_period / spacing)))
                        : static_cast<int>(n);
  Resampled pass = resampleByArcLength(points, params, chord_period, count);
  input_arc_lengths_ = pass.input_arc_lengths;

  // Pass 2: the resampled points' parameter is (almost) arc length; once more makes the
  // final knots uniform in true arc length to ~1e-9 relative.
  std::vector<double> uniform(static_cast<std::size_t>(count));
  for (int j = 0; j < count; ++j) uniform[static_cast<std::size_t>(j)] = pass.length * j / count;
  const double first_length = pass.length;
  pass = resampleByArcLength(pass.points, uniform, first_length, count);
  for (double& s : input_arc_lengths_) s *= pass.length / first_length;

  length_ = pass.length;
  knot_points_ = pass.points;
  std::vector<double> xs(static_cast<std::size_t>(count)), ys(static_cast<std::size_t>(count));
  for (int j = 0; j < count; ++j) {
    const auto k = static_cast<std::size_t>(j);
    uniform[k] = length_ * j / count;
    xs[k] = knot_points_[k].x;
    ys[k] = knot_points_[k].y;
  }
  x_ = PeriodicSpline(uniform, xs, length_);
  y_ = PeriodicSpline(uniform, ys, length_);
}

double ClosedCurve::wrap(double s) const {
  double wrapped = std::fmod(s, length_);
  if (wrapped < 0.0) wrapped += length_;
  if (wrapped >= length_) wrapped = 0.0;  // fmod of -tiny + L rounds to L
  return wrapped;
}

double ClosedCurve::arcDistance(double from, double to) const {
  double d = wrap(to - from);
  if (d >= 0.5 * length_) d -= length_;
  return d;
}

namespace {

/// The signed curvature of a plane curve from its coordinates' derivatives [1/m].
double curvatureOf(const SplineSample& x, const SplineSample& y) {
  const double speed_squared = x.first * x.first + y.first * y.first;
  return (x.first * y.second - y.first * x.second) / (speed_squared * std::sqrt(speed_squared));
}

}  // namespace

CurveSample ClosedCurve::evaluate(double s) const {
  const SplineSample x = x_.evaluate(s);
  const SplineSample y = y_.evaluate(s);
  CurveSample sample;
  sample.x = x.value;
  sample.y = y.value;
  sample.heading = std::atan2(y.first, x.first);
  sample.curvature = curvatureOf(x, y);
  return sample;
}

Point2 ClosedCurve::position(double s) const { return {x_(s), y_(s)}; }

double ClosedCurve::curvature(double s) const {
  // Without evaluate()'s heading: an atan2 the dynamics, which ask this at every RK4 stage,
  // do not need (2 % of an RTI step's instructions).
  return curvatureOf(x_.evaluate(s), y_.evaluate(s));
}

std::vector<double> ClosedCurve::knotArcLengths() const { return x_.knots(); }

double ClosedCurve::integratedSquaredCurvature() const {
  // Simpson's rule on each knot interval (midpoints included): exact enough for splines.
  const std::vector<double>& knots = x_.knots();
  const double h = length_ / static_cast<double>(knots.size());
  double sum = 0.0;
  for (double s : knots) {
    const double k0 = curvature(s);
    const double km = curvature(s + 0.5 * h);
    const double k1 = curvature(s + h);
    sum += h / 6.0 * (k0 * k0 + 4.0 * km * km + k1 * k1);
  }
  return sum;
}

bool ClosedCurve::localSearch(Point2 p, double s_start, CurveProjection& result) const {
  // Newton on g(s) = (r(s) - p) . r'(s) = 0, the stationarity of half the squared distance;
  // g'(s) = |r'|^2 + (r - p) . r''. Steps are limited to a knot spacing so that the search
  // stays on the branch of the curve it starts on (tight hairpins, the lap seam).
  const double max_step = std::max(1.0, length_ / static_cast<double>(x_.knots().size()));
  double s = s_start;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const SplineSample x = x_.evaluate(s);
    const SplineSample y = y_.evaluate(s);
    const double dx = x.value - p.x;
    const double dy = y.value - p.y;
    const double g = dx * x.first + dy * y.first;
    const double gp = x.first * x.first + y.first * y.first + dx * x.second + dy * y.second;
    // Past the centre of curvature the distance has a maximum here: gradient step instead.
    double step = gp > 0.1 ? -g / gp : -g;
    step = std::clamp(step, -max_step, max_step);
    s += step;
    if (std::abs(step) < 1e-11) {
      const SplineSample xe = x_.evaluate(s);
      const SplineSample ye = y_.evaluate(s);
      const double norm = std::hypot(xe.first, ye.first);
      // Left normal is (-y', x') / |r'|.
      result.s = wrap(s);
      result.lateral = (-(p.x - xe.value) * ye.first + (p.y - ye.value) * xe.first) / norm;
      result.heading = std::atan2(ye.first, xe.first);
      result.converged = true;
      return true;
    }
  }
  return false;
}

CurveProjection ClosedCurve::project(Point2 p) const {
  std::size_t best = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < knot_points_.size(); ++k) {
    const double d = std::hypot(knot_points_[k].x - p.x, knot_points_[k].y - p.y);
    if (d < best_distance) {
      best_distance = d;
      best = k;
    }
  }
  CurveProjection result;
  const double s_best = x_.knots()[best];
  if (!localSearch(p, s_best, result)) {
    // Not converged (a point at the centre of a circle): the nearest knot is the answer.
    const CurveSample at = evaluate(s_best);
    result.s = wrap(s_best);
    result.lateral = -(p.x - at.x) * std::sin(at.heading) + (p.y - at.y) * std::cos(at.heading);
    result.heading = at.heading;
    result.converged = false;
  }
  return result;
}

CurveProjection ClosedCurve::project(Point2 p, double s_hint) const {
  CurveProjection result;
  if (localSearch(p, s_hint, result)) return result;
  return project(p);
}

}  // namespace kart
