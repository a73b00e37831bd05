#pragma once
// A race track: a closed centre line with left and right widths, the Frenet frame along it,
// and the track files of the racetrack-database format.
//
// Conventions (KART.md): world frame x east, y north, yaw counter-clockwise from +x;
// s is arc length along the centre line; e_y is the lateral offset, positive to the left;
// e_psi = yaw - centre-line heading, in (-pi, pi]; kappa > 0 for left turns.

#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "common/range.h"
#include "tracks/closed_curve.h"

namespace kart {

/// A pose in the world frame.
struct Pose2 {
  double x = 0.0;    ///< [m]
  double y = 0.0;    ///< [m]
  double yaw = 0.0;  ///< heading, counter-clockwise from +x [rad]
};

/// A pose in the track's Frenet frame.
struct FrenetPose {
  double s = 0.0;      ///< arc length along the centre line, in [0, L) [m]
  double e_y = 0.0;    ///< lateral offset from the centre line, positive left [m]
  double e_psi = 0.0;  ///< heading error yaw - centre-line heading, in (-pi, pi] [rad]
};

/// One row of a track file: a centre-line point and the widths to either edge.
struct TrackPoint {
  double x = 0.0;            ///< [m]
  double y = 0.0;            ///< [m]
  double width_right = 0.0;  ///< centre line to right edge [m], > 0
  double width_left = 0.0;   ///< centre line to left edge [m], > 0
};

/// How strictly a track file is checked.
struct TrackLoadOptions {
  /// A centre line that crosses itself is refused unless this is set (figure-eight circuits
  /// with a bridge, such as Suzuka, cross themselves on purpose).
  bool allow_self_crossing = false;
  /// Knot spacing of the arc-length spline [m]; 0 keeps the file's point count.
  double spacing_m = 0.0;
};

/// Immutable track geometry. Cheap to query at any s (wrapping around the lap).
class Track {
 public:
  /// Builds a track from validated points (see parseTrack for the checks) and a name.
  Track(std::string name, const std::vector<TrackPoint>& points, double spacing_m = 0.0);

  /// Name, e.g. the file's stem ("indoor180").
  const std::string& name() const { return name_; }
  /// Lap length [m].
  double length() const { return centre_.length(); }
  /// The centre line.
  const ClosedCurve& centreLine() const { return centre_; }

  /// Centre-line position, heading and curvature at s.
  CurveSample evaluate(double s) const { return centre_.evaluate(s); }
  /// Curvature kappa(s) [1/m], positive for left turns.
  double curvature(double s) const { return centre_.curvature(s); }
  /// Distance from the centre line to the left edge at s [m].
  double widthLeft(double s) const { return interpolateWidth(width_left_, s); }
  /// Distance from the centre line to the right edge at s [m].
  double widthRight(double s) const { return interpolateWidth(width_right_, s); }

  /// World pose to Frenet pose by global search (use when no previous s is known).
  FrenetPose toFrenet(const Pose2& pose) const;
  /// World pose to Frenet pose by a local search from `s_hint` (the last known s): a few
  /// spline evaluations, continuous across the lap seam.
  FrenetPose toFrenet(const Pose2& pose, double s_hint) const;
  /// Frenet pose to world pose.
  Pose2 toWorld(const FrenetPose& frenet) const;

  /// Centre-line points with widths at the knots (uniform arc length).
  std::vector<TrackPoint> knotPoints() const;

 private:
  double interpolateWidth(const std::vector<double>& widths, double s) const;
  FrenetPose frenetFrom(const CurveProjection& projection, double yaw) const;

  std::string name_;
  ClosedCurve centre_;
  std::vector<double> width_left_;   // at the centre line's knots
  std::vector<double> width_right_;  // at the centre line's knots
};

/// The largest |x|, |y| of a track point [m] and the largest width on either side [m] a
/// track file may have.
inline constexpr double kMaxTrackCoordinate = 1e6;
inline constexpr double kMaxTrackWidth = 1e3;
/// A track's width on either side [m]: from a hand's breadth (no kart fits a track narrower
/// than twice this) to kMaxTrackWidth.
inline constexpr Range kTrackWidthRange{0.1, kMaxTrackWidth};
/// The shortest centre line [m], and the least it must span across its principal axis [m]
/// (points on one line enclose nothing).
inline constexpr double kMinTrackLength = 10.0;
inline constexpr double kMinTrackExtent = 1.0;

/// Reads a track in the racetrack-database CSV format `# x_m,y_m,w_tr_right_m,w_tr_left_m`
/// (closed loop implied). Throws InputError naming `source`, the line and the field for:
/// a wrong header or column count, non-numeric or non-finite values, coordinates beyond
/// kMaxTrackCoordinate, widths outside kTrackWidthRange, fewer than 4 points, a point
/// repeating the one before (or the last repeating the first), a line that turns back on
/// itself, shorter than kMinTrackLength or straight (narrower than kMinTrackExtent across),
/// and a centre line whose edges cross, touch or overlap (unless allowed).
std::vector<TrackPoint> parseTrackPoints(std::istream& in, const std::string& source,
                                         const TrackLoadOptions& options = {});

/// Loads a track file; the track is named after the file's stem. Throws InputError for what
/// parseTrackPoints() refuses, for a centre line whose curve cannot be built, and (unless
/// self-crossing is allowed) for a track that lies over itself (checkEdgesApart).
Track loadTrack(const std::string& path, const TrackLoadOptions& options = {});

/// Throws InputError naming `source` if two parts of `track` more than two widths apart
/// along it lie over each other: knots closer than the widths they turn towards each other
/// (their edges touch or overlap).
void checkEdgesApart(const Track& track, const std::string& source);

/// Writes `track` in the format parseTrackPoints reads: its knot points (uniform arc
/// length) with their widths.
void writeTrack(std::ostream& out, const Track& track);

/// Reads a closed path `# x_m,y_m` (a reference or race line), with the same checks as a
/// track's centre line.
std::vector<Point2> loadPath(const std::string& path);

/// Wraps an angle into (-pi, pi].
double wrapAngle(double angle);

}  // namespace kart
