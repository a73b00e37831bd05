#include "render/mesh.h"

#include <cmath>

namespace kart::render {

namespace {

constexpr float kPi = 3.14159265358979f;

Vertex vertexOf(const Eigen::Vector3f& p, const Eigen::Vector3f& n, const Eigen::Vector3f& c) {
  return Vertex{{p.x(), p.y(), p.z()}, {n.x(), n.y(), n.z()}, {c.x(), c.y(), c.z()}};
}

}  // namespace

void MeshData::triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                        const Eigen::Vector3f& c, const Eigen::Vector3f& normal,
                        const Eigen::Vector3f& colour) {
  vertices.push_back(vertexOf(a, normal, colour));
  vertices.push_back(vertexOf(b, normal, colour));
  vertices.push_back(vertexOf(c, normal, colour));
}

void MeshData::quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                    const Eigen::Vector3f& d, const Eigen::Vector3f& normal,
                    const Eigen::Vector3f& colour) {
  triangle(a, b, c, normal, colour);
  triangle(a, c, d, normal, colour);
}

void MeshData::ribbon(const std::vector<Point2>& path, double inner, double outer, double z,
                      const Eigen::Vector3f& colour, bool closed) {
  const std::size_t n = path.size();
  if (n < 2) return;
  // The left normal at each point from its neighbours (one-sided at open ends).
  std::vector<Eigen::Vector2d> normals(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t prev = i > 0 ? i - 1 : (closed ? n - 1 : 0);
    const std::size_t next = i + 1 < n ? i + 1 : (closed ? 0 : n - 1);
    Eigen::Vector2d tangent(path[next].x - path[prev].x, path[next].y - path[prev].y);
    if (tangent.norm() < 1e-12) tangent = Eigen::Vector2d::UnitX();
    tangent.normalize();
    normals[i] = Eigen::Vector2d(-tangent.y(), tangent.x());
  }
  const Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  const auto at = [&](std::size_t i, double offset) {
    return Eigen::Vector3f(static_cast<float>(path[i].x + offset * normals[i].x()),
                           static_cast<float>(path[i].y + offset * normals[i].y()),
                           static_cast<float>(z));
  };
  const std::size_t segments = closed ? n : n - 1;
  for (std::size_t i = 0; i < segments; ++i) {
    const std::size_t j = (i + 1) % n;
    // Counter-clockwise from above whichever side is the outer one.
    if (outer > inner) {
      quad(at(i, inner), at(j, inner), at(j, outer), at(i, outer), up, colour);
    } else {
      quad(at(i, outer), at(i, inner), at(j, inner), at(j, outer), up, colour);
    }
  }
}

void MeshData::box(const Eigen::Affine3f& pose, const Eigen::Vector3f& half,
                   const Eigen::Vector3f& colour) {
  const Eigen::Matrix3f r = pose.linear();
  for (int axis = 0; axis < 3; ++axis) {
    for (const float sign : {-1.0f, 1.0f}) {
      Eigen::Vector3f normal = Eigen::Vector3f::Zero();
      normal(axis) = sign;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      Eigen::Vector3f corners[4];
      const float us[4] = {-1, 1, 1, -1}, vs[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3f p = normal.cwiseProduct(half);
        p(u) = us[k] * half(u);
        p(v) = vs[k] * sign * half(v);  // keeps the winding counter-clockwise outside
        corners[k] = pose * p;
      }
      quad(corners[0], corners[1], corners[2], corners[3], r * normal, colour);
    }
  }
}

void MeshData::cylinder(const Eigen::Affine3f& pose, float radius, float half_width,
                        const Eigen::Vector3f& colour, int segments) {
  const Eigen::Matrix3f r = pose.linear();
  const Eigen::Vector3f hub_colour = colour * 2.5f;  // lighter rims, so the wheel reads as one
  for (int k = 0; k < segments; ++k) {
    const float a0 = 2.0f * kPi * static_cast<float>(k) / static_cast<float>(segments);
    const float a1 = 2.0f * kPi * static_cast<float>(k + 1) / static_cast<float>(segments);
    const Eigen::Vector3f d0(std::cos(a0), 0.0f, std::sin(a0)),
        d1(std::cos(a1), 0.0f, std::sin(a1));
    const Eigen::Vector3f w(0.0f, half_width, 0.0f);
    // Tread.
    const Eigen::Vector3f p0 = radius * d0, p1 = radius * d1;
    const Eigen::Vector3f mid_normal = r * (d0 + d1).normalized();
    quad(pose * (p0 - w), pose * (p1 - w), pose * (p1 + w), pose * (p0 + w), mid_normal, colour);
    // Both faces.
    const Eigen::Vector3f y = r * Eigen::Vector3f::UnitY();
    triangle(pose * w, pose * (p1 + w), pose * (p0 + w), y, hub_colour);
    triangle(pose * (-w), pose * (p0 - w), pose * (p1 - w), -y, hub_colour);
  }
}

void MeshData::sphere(const Eigen::Affine3f& pose, float radius, const Eigen::Vector3f& colour,
                      int segments) {
  const Eigen::Matrix3f r = pose.linear();
  const auto point = [&](int i, int j) {
    const float theta = kPi * static_cast<float>(i) / static_cast<float>(segments);
    const float phi = 2.0f * kPi * static_cast<float>(j) / static_cast<float>(segments);
    return Eigen::Vector3f(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                           std::cos(theta));
  };
  for (int i = 0; i < segments; ++i) {
    for (int j = 0; j < segments; ++j) {
      const Eigen::Vector3f a = point(i, j), b = point(i + 1, j), c = point(i + 1, j + 1),
                            d = point(i, j + 1);
      const Eigen::Vector3f normal = r * (a + b + c + d).normalized();
      quad(pose * (radius * a), pose * (radius * b), pose * (radius * c), pose * (radius * d),
           normal, colour);
    }
  }
}

}  // namespace kart::render
