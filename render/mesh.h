#pragma once
// Triangle meshes on the CPU: coloured, with normals, built from the few shapes the scene
// needs (ribbons along a path, boxes, cylinders, spheres). Internal to render/.

#include <Eigen/Geometry>
#include <vector>

#include "tracks/closed_curve.h"

namespace kart::render {

/// One vertex: position [m], unit normal and RGB colour, as the shader reads them.
struct Vertex {
  float position[3];
  float normal[3];
  float colour[3];
};

/// A triangle list (three vertices a triangle).
struct MeshData {
  std::vector<Vertex> vertices;

  void clear() { vertices.clear(); }
  /// One triangle with the given normal and colour.
  void triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                const Eigen::Vector3f& normal, const Eigen::Vector3f& colour);
  /// A quad a-b-c-d (counter-clockwise seen from the normal's side).
  void quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
            const Eigen::Vector3f& d, const Eigen::Vector3f& normal, const Eigen::Vector3f& colour);
  /// A flat strip on the plane z = `z` between the lateral offsets `inner` and `outer`
  /// [m, left positive] of the polyline `path` (its own normals); `closed` joins the ends.
  void ribbon(const std::vector<Point2>& path, double inner, double outer, double z,
              const Eigen::Vector3f& colour, bool closed);
  /// An axis-aligned box of half extents `half` placed by `pose`.
  void box(const Eigen::Affine3f& pose, const Eigen::Vector3f& half, const Eigen::Vector3f& colour);
  /// A cylinder along the pose's y axis (a wheel): radius, half width, `segments` facets.
  void cylinder(const Eigen::Affine3f& pose, float radius, float half_width,
                const Eigen::Vector3f& colour, int segments = 24);
  /// A sphere (a helmet) of `radius` at the pose's origin.
  void sphere(const Eigen::Affine3f& pose, float radius, const Eigen::Vector3f& colour,
              int segments = 16);
};

}  // namespace kart::render
