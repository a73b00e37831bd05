# kart_tracks: track geometry (splines, arc length, curvature, Frenet frame), track files,
# and the minimum-curvature reference line.
kart_add_library(kart_tracks
  SOURCES periodic_spline.cpp closed_curve.cpp track.cpp reference_line.cpp min_curvature.cpp
  DEPS kart_common Eigen3::Eigen)
