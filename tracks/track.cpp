#include "tracks/track.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>

#include "common/csv.h"
#include "common/input_error.h"
#include "common/range.h"

namespace kart {
namespace {

constexpr double kRepeatTolerance = 1e-6;  // [m]: closer consecutive points are repeats

double cross(Point2 o, Point2 a, Point2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

/// Whether `p`, collinear with the segment a-b, lies on it (its ends included).
bool onSegment(Point2 a, Point2 b, Point2 p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

/// Whether the closed segments a-b and c-d share a point: a proper crossing, a touch (an end
/// on the other segment) or a collinear overlap. Exact up to the orientation's rounding.
bool segmentsIntersect(Point2 a, Point2 b, Point2 c, Point2 d) {
  const double d1 = cross(c, d, a);
  const double d2 = cross(c, d, b);
  const double d3 = cross(a, b, c);
  const double d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  return (d1 == 0 && onSegment(c, d, a)) || (d2 == 0 && onSegment(c, d, b)) ||
         (d3 == 0 && onSegment(a, b, c)) || (d4 == 0 && onSegment(a, b, d));
}

/// A closed polyline's edge: from point `index` to the next, of polyline `line`.
struct Edge {
  int line;
  std::size_t index;
};

/// The first pair of edges of the closed polylines `lines` that share a point, but for pairs
/// `ignore(e, f)` says may (found by a sweep over the edges sorted by their smallest x).
template <typename Ignore>
std::optional<std::pair<Edge, Edge>> findContact(const std::vector<std::vector<Point2>>& lines,
                                                 Ignore&& ignore) {
  std::vector<Edge> edges;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    for (std::size_t i = 0; i < lines[l].size(); ++i) edges.push_back({static_cast<int>(l), i});
  }
  const auto from = [&](const Edge& e) { return lines[static_cast<std::size_t>(e.line)][e.index]; };
  const auto to = [&](const Edge& e) {
    const auto& line = lines[static_cast<std::size_t>(e.line)];
    return line[(e.index + 1) % line.size()];
  };
  const auto min_x = [&](const Edge& e) { return std::min(from(e).x, to(e).x); };
  const auto max_x = [&](const Edge& e) { return std::max(from(e).x, to(e).x); };
  std::sort(edges.begin(), edges.end(),
            [&](const Edge& a, const Edge& b) { return min_x(a) < min_x(b); });
  for (std::size_t a = 0; a < edges.size(); ++a) {
    for (std::size_t b = a + 1; b < edges.size() && min_x(edges[b]) <= max_x(edges[a]); ++b) {
      if (ignore(edges[a], edges[b])) continue;
      if (segmentsIntersect(from(edges[a]), to(edges[a]), from(edges[b]), to(edges[b]))) {
        return std::make_pair(edges[a], edges[b]);
      }
    }
  }
  return std::nullopt;
}

// First pair (i, j), i < j, of non-adjacent edges i -> i+1 and j -> j+1 of the closed polygon
// `points` that share a point (cross, touch or overlap).
std::optional<std::pair<std::size_t, std::size_t>> findSelfCrossing(
    const std::vector<Point2>& points) {
  const std::size_t n = points.size();
  if (n < 4) return std::nullopt;  // a triangle cannot cross itself
  const auto adjacent = [n](const Edge& e, const Edge& f) {
    const std::size_t gap = e.index > f.index ? e.index - f.index : f.index - e.index;
    return gap <= 1 || gap == n - 1;  // adjacent edges share a point
  };
  const auto contact = findContact({points}, adjacent);
  if (!contact) return std::nullopt;
  return std::make_pair(std::min(contact->first.index, contact->second.index),
                        std::max(contact->first.index, contact->second.index));
}

void checkPolygon(const std::vector<Point2>& points, const std::vector<int>& lines,
                  const std::string& source) {
  if (points.size() < 4) {
    throw InputError(
        source, 0, "",
        "a closed track needs at least 4 points, found " + std::to_string(points.size()));
  }
  const std::size_t n = points.size();
  double length = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t prev = (i + n - 1) % n;
    const double step = std::hypot(points[i].x - points[prev].x, points[i].y - points[prev].y);
    length += step;
    if (step < kRepeatTolerance) {
      const std::string what =
          i == 0 ? "the last point repeats the first (the loop closes by itself; remove it)"
                 : "point repeats the one on line " + std::to_string(lines[prev]);
      throw InputError(source, lines[i == 0 ? prev : i], "", what);
    }
    // Two edges in a row along one line, the second going back over the first.
    const Point2 a = points[prev], b = points[i], c = points[(i + 1) % n];
    if (cross(a, b, c) == 0.0 && (b.x - a.x) * (c.x - b.x) + (b.y - a.y) * (c.y - b.y) < 0.0) {
      throw InputError(source, lines[i], "", "the line turns back on itself at this point");
    }
  }
  if (!(length >= kMinTrackLength)) {
    throw InputError(source, 0, "",
                     "the line is " + Range::number(length) + " m long; a track needs at least " +
                         Range::number(kMinTrackLength) + " m");
  }
  // Its extent across its principal axis: 0 for points on one line, however many.
  double mean_x = 0.0, mean_y = 0.0;
  for (const Point2& p : points) {
    mean_x += p.x / static_cast<double>(n);
    mean_y += p.y / static_cast<double>(n);
  }
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (const Point2& p : points) {
    sxx += (p.x - mean_x) * (p.x - mean_x);
    sxy += (p.x - mean_x) * (p.y - mean_y);
    syy += (p.y - mean_y) * (p.y - mean_y);
  }
  const double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);  // the major axis
  const double across_x = -std::sin(angle), across_y = std::cos(angle);
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const Point2& p : points) {
    const double across = (p.x - mean_x) * across_x + (p.y - mean_y) * across_y;
    low = std::min(low, across);
    high = std::max(high, across);
  }
  if (!(high - low >= kMinTrackExtent)) {
    throw InputError(source, 0, "",
                     "the line is straight: its points span " + Range::number(high - low) +
                         " m across it; a closed track needs at least " +
                         Range::number(kMinTrackExtent) + " m");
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
      if (!kTrackWidthRange.contains(row[c])) {
        throw InputError(source, table.lines[r], table.columns[c],
                         kTrackWidthRange.refusal(row[c]));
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

void checkEdgesApart(const Track& track, const std::string& source) {
  const std::vector<TrackPoint> knots = track.knotPoints();
  const std::size_t n = knots.size();
  const double spacing = track.length() / static_cast<double>(n);
  std::vector<Point2> tangent(n);
  double widest = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double heading = track.evaluate(spacing * static_cast<double>(i)).heading;
    tangent[i] = {std::cos(heading), std::sin(heading)};
    widest = std::max({widest, knots[i].width_left, knots[i].width_right});
  }
  // Knots within two widths of each other along the track are one corner's; further apart,
  // two knots closer than their widths towards each other put asphalt on asphalt.
  const auto window = static_cast<std::size_t>(std::ceil(2.0 * widest / spacing)) + 1;
  const double cell = 2.0 * widest;
  const auto key = [cell](double x, double y) {
    return std::make_pair(static_cast<long long>(std::floor(x / cell)),
                          static_cast<long long>(std::floor(y / cell)));
  };
  std::map<std::pair<long long, long long>, std::vector<std::size_t>> grid;
  for (std::size_t i = 0; i < n; ++i) grid[key(knots[i].x, knots[i].y)].push_back(i);
  // The width of knot a on the side that faces the point (x, y).
  const auto facing = [&](std::size_t a, double x, double y) {
    const double side = tangent[a].x * (y - knots[a].y) - tangent[a].y * (x - knots[a].x);
    return side > 0.0 ? knots[a].width_left : knots[a].width_right;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const auto [cx, cy] = key(knots[i].x, knots[i].y);
    for (long long gx = cx - 1; gx <= cx + 1; ++gx) {
      for (long long gy = cy - 1; gy <= cy + 1; ++gy) {
        const auto found = grid.find({gx, gy});
        if (found == grid.end()) continue;
        for (const std::size_t j : found->second) {
          const std::size_t gap = i > j ? i - j : j - i;
          if (j <= i || std::min(gap, n - gap) <= window) continue;
          const double distance = std::hypot(knots[j].x - knots[i].x, knots[j].y - knots[i].y);
          const double room = facing(i, knots[j].x, knots[j].y) + facing(j, knots[i].x, knots[i].y);
          if (distance < room) {
            throw InputError(
                source, 0, "",
                "the track overlaps itself: at s = " +
                    Range::number(std::round(spacing * static_cast<double>(i))) +
                    " m and s = " + Range::number(std::round(spacing * static_cast<double>(j))) +
                    " m the centre line is " + Range::number(std::round(distance * 100) / 100) +
                    " m apart, less than the " + Range::number(std::round(room * 100) / 100) +
                    " m of track between them");
          }
        }
      }
    }
  }
}

Track loadTrack(const std::string& path, const TrackLoadOptions& options) {
  requireReadableFile(path, "track file");
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open track file");
  const auto points = parseTrackPoints(in, path, options);
  std::optional<Track> track;
  try {
    track.emplace(std::filesystem::path(path).stem().string(), points, options.spacing_m);
  } catch (const std::invalid_argument& e) {
    // A centre line the checks above let through but whose curve cannot be built.
    throw InputError(path, 0, "", std::string("not a usable centre line: ") + e.what());
  }
  if (!options.allow_self_crossing) checkEdgesApart(*track, path);
  return std::move(*track);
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
