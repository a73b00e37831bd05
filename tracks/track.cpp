#include "tracks/track.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>

#include "common/csv.h"
#include "common/input_error.h"

namespace kart {
namespace {

constexpr double kRepeatTolerance = 1e-6;  // [m]: closer consecutive points are repeats

double cross(Point2 o, Point2 a, Point2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

bool segmentsIntersect(Point2 a, Point2 b, Point2 c, Point2 d) {
  const double d1 = cross(c, d, a);
  const double d2 = cross(c, d, b);
  const double d3 = cross(a, b, c);
  const double d4 = cross(a, b, d);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 &&
         d4 != 0;
}

// First pair (i, j) of non-adjacent polygon edges i -> i+1 and j -> j+1 that cross, found by
// a sweep over the edges sorted by their smallest x.
std::optional<std::pair<std::size_t, std::size_t>> findSelfCrossing(
    const std::vector<Point2>& points) {
  const std::size_t n = points.size();
  if (n < 4) return std::nullopt;  // a triangle cannot cross itself
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  auto min_x = [&](std::size_t i) { return std::min(points[i].x, points[(i + 1) % n].x); };
  auto max_x = [&](std::size_t i) { return std::max(points[i].x, points[(i + 1) % n].x); };
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return min_x(a) < min_x(b); });
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t i = order[a];
    for (std::size_t b = a + 1; b < n && min_x(order[b]) <= max_x(i); ++b) {
      const std::size_t j = order[b];
      const std::size_t gap = i > j ? i - j : j - i;
      if (gap <= 1 || gap == n - 1) continue;  // adjacent edges share a point
      if (segmentsIntersect(points[i], points[(i + 1) % n], points[j], points[(j + 1) % n])) {
        return std::make_pair(std::min(i, j), std::max(i, j));
      }
    }
  }
  return std::nullopt;
}

void checkPolygon(const std::vector<Point2>& points, const std::vector<int>& lines,
                  const std::string& source) {
  if (points.size() < 4) {
    throw InputError(
        source, 0, "",
        "a closed track needs at least 4 points, found " + std::to_string(points.size()));
  }
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t prev = (i + n - 1) % n;
    if (std::hypot(points[i].x - points[prev].x, points[i].y - points[prev].y) < kRepeatTolerance) {
      const std::string what =
          i == 0 ? "the last point repeats the first (the loop closes by itself; remove it)"
                 : "point repeats the one on line " + std::to_string(lines[prev]);
      throw InputError(source, lines[i == 0 ? prev : i], "", what);
    }
  }
}

void checkHeader(const CsvTable& table, const std::vector<std::string>& expected) {
  if (table.columns.size() != expected.size()) {
    std::string names;
    for (const auto& e : expected) names += (names.empty() ? "" : ",") + e;
    throw InputError(table.source, 1, "",
                     "expected the header '# " + names + "', found " +
                         std::to_string(table.columns.size()) + " columns");
  }
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (table.columns[i] != expected[i]) {
      throw InputError(table.source, 1, table.columns[i],
                       "expected column '" + expected[i] + "' here");
    }
  }
}

}  // namespace

void writeTrack(std::ostream& out, const Track& track) {
  const std::ios::fmtflags flags = out.flags();
  const std::streamsize precision = out.precision(10);
  out << "# x_m,y_m,w_tr_right_m,w_tr_left_m\n";
  for (const TrackPoint& p : track.knotPoints()) {
    out << p.x << ',' << p.y << ',' << p.width_right << ',' << p.width_left << '\n';
  }
  out.flags(flags);
  out.precision(precision);
}

double wrapAngle(double angle) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double wrapped = std::fmod(angle + std::numbers::pi, kTwoPi);
  if (wrapped <= 0.0) wrapped += kTwoPi;
  return wrapped - std::numbers::pi;
}

std::vector<TrackPoint> parseTrackPoints(std::istream& in, const std::string& source,
                                         const TrackLoadOptions& options) {
  const CsvTable table = readCsv(in, source);
  checkHeader(table, {"x_m", "y_m", "w_tr_right_m", "w_tr_left_m"});
  std::vector<TrackPoint> points;
  std::vector<Point2> centre;
  points.reserve(table.rows.size());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    for (std::size_t c = 0; c < 2; ++c) {
      if (!(std::abs(row[c]) <= kMaxTrackCoordinate)) {
        throw InputError(source, table.lines[r], table.columns[c],
                         "coordinate must be within +-1e6 m, found " + std::to_string(row[c]));
      }
    }
    for (std::size_t c = 2; c < 4; ++c) {
      if (!(row[c] > 0.0 && row[c] <= kMaxTrackWidth)) {
        throw InputError(source, table.lines[r], table.columns[c],
                         "width must be in (0, 1000] m, found " + std::to_string(row[c]));
      }
    }
    points.push_back({row[0], row[1], row[2], row[3]});
    centre.push_back({row[0], row[1]});
  }
  checkPolygon(centre, table.lines, source);
  if (!options.allow_self_crossing) {
    if (const auto crossing = findSelfCrossing(centre)) {
      const auto [i, j] = *crossing;
      throw InputError(source, table.lines[i], "",
                       "the centre line crosses itself (segment from this line crosses the one "
                       "from line " +
                           std::to_string(table.lines[j]) + ")");
    }
  }
  return points;
}

Track loadTrack(const std::string& path, const TrackLoadOptions& options) {
  requireReadableFile(path, "track file");
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open track file");
  const auto points = parseTrackPoints(in, path, options);
  try {
    return Track(std::filesystem::path(path).stem().string(), points, options.spacing_m);
  } catch (const std::invalid_argument& e) {
    // A centre line the checks above let through but whose curve cannot be built.
    throw InputError(path, 0, "", std::string("not a usable centre line: ") + e.what());
  }
}

std::vector<Point2> loadPath(const std::string& path) {
  const CsvTable table = readCsvFile(path);
  checkHeader(table, {"x_m", "y_m"});
  std::vector<Point2> points;
  for (const auto& row : table.rows) points.push_back({row[0], row[1]});
  checkPolygon(points, table.lines, path);
  return points;
}

Track::Track(std::string name, const std::vector<TrackPoint>& points, double spacing_m)
    : name_(std::move(name)) {
  std::vector<Point2> centre;
  centre.reserve(points.size());
  for (const auto& p : points) centre.push_back({p.x, p.y});
  centre_ = ClosedCurve(centre, spacing_m);

  // Widths: piecewise linear in s between the input points, sampled at the knots.
  const std::vector<double>& s_in = centre_.inputArcLengths();
  const std::vector<double> knots = centre_.knotArcLengths();
  const std::size_t n = points.size();
  width_left_.resize(knots.size());
  width_right_.resize(knots.size());
  std::size_t segment = 0;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    while (segment + 1 < n && s_in[segment + 1] <= knots[k]) ++segment;
    const std::size_t next = (segment + 1) % n;
    const double s1 = segment + 1 < n ? s_in[segment + 1] : length();
    const double t = (knots[k] - s_in[segment]) / (s1 - s_in[segment]);
    width_left_[k] = (1 - t) * points[segment].width_left + t * points[next].width_left;
    width_right_[k] = (1 - t) * points[segment].width_right + t * points[next].width_right;
  }
}

double Track::interpolateWidth(const std::vector<double>& widths, double s) const {
  const double u = centre_.wrap(s) / length() * static_cast<double>(widths.size());
  const auto i = std::min(static_cast<std::size_t>(u), widths.size() - 1);
  const double t = u - static_cast<double>(i);
  return (1 - t) * widths[i] + t * widths[(i + 1) % widths.size()];
}

FrenetPose Track::frenetFrom(const CurveProjection& projection, double yaw) const {
  FrenetPose frenet;
  frenet.s = projection.s;
  frenet.e_y = projection.lateral;
  frenet.e_psi = wrapAngle(yaw - projection.heading);
  return frenet;
}

FrenetPose Track::toFrenet(const Pose2& pose) const {
  return frenetFrom(centre_.project({pose.x, pose.y}), pose.yaw);
}

FrenetPose Track::toFrenet(const Pose2& pose, double s_hint) const {
  return frenetFrom(centre_.project({pose.x, pose.y}, s_hint), pose.yaw);
}

Pose2 Track::toWorld(const FrenetPose& frenet) const {
  const CurveSample c = centre_.evaluate(frenet.s);
  return {c.x - frenet.e_y * std::sin(c.heading), c.y + frenet.e_y * std::cos(c.heading),
          wrapAngle(c.heading + frenet.e_psi)};
}

std::vector<TrackPoint> Track::knotPoints() const {
  const std::vector<double> knots = centre_.knotArcLengths();
  std::vector<TrackPoint> points(knots.size());
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const Point2 p = centre_.position(knots[k]);
    points[k] = {p.x, p.y, width_right_[k], width_left_[k]};
  }
  return points;
}

}  // namespace kart
