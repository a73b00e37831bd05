#pragma once
// A reference line given as a lateral offset n(s) from a track's centre line: the terminal
// reference of the NMPC (e_y_ref, e_psi_ref) and a drawable path.

#include <vector>

#include "tracks/track.h"

namespace kart {

/// Offsets n(s) of a line from the centre line of one track, as a periodic cubic spline in
/// the centre line's arc length. Immutable.
class ReferenceLine {
 public:
  /// The line with offsets `offsets[i]` [m, positive left] at centre-line arc lengths `s[i]`
  /// (strictly increasing within one lap; at least 3).
  ReferenceLine(const Track& track, std::vector<double> s, const std::vector<double>& offsets);

  /// The centre line itself (n = 0).
  static ReferenceLine centreLine(const Track& track);
  /// A closed path in world coordinates (e.g. a race line file) expressed in the track's
  /// Frenet frame by projecting each point onto the centre line.
  static ReferenceLine fromPath(const Track& track, const std::vector<Point2>& path);

  /// e_y_ref(s): the line's lateral offset from the centre line [m], positive left.
  double lateralOffset(double s) const { return offset_(s); }
  /// e_psi_ref(s): the line's heading relative to the centre line [rad],
  /// atan2(n'(s), 1 - kappa(s) n(s)).
  double headingOffset(double s) const { return heading_(s); }

  /// Centre-line arc lengths of the samples [m].
  const std::vector<double>& arcLengths() const { return s_; }
  /// The line's world points at the samples.
  const std::vector<Point2>& path() const { return path_; }
  /// Integral of the line's own curvature squared over one lap [1/m].
  double integratedSquaredCurvature() const;

 private:
  std::vector<double> s_;
  std::vector<Point2> path_;
  PeriodicSpline offset_;
  PeriodicSpline heading_;
};

}  // namespace kart
