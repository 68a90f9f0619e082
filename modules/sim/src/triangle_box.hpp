#pragma once
// Exact triangle / axis-aligned box overlap by the separating axis theorem (Akenine-Moeller,
// "Fast 3D Triangle-Box Overlap Testing", 2001): 3 box axes, the triangle's normal, and the 9
// cross products of box axes and triangle edges. Touching counts as overlap (closed box).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace csqmi::sim::detail {

/// True when the closed box (centre, half extents) and the triangle (a, b, c) intersect.
[[nodiscard]] inline bool triangleBoxOverlap(const Eigen::Vector3d& centre,
                                             const Eigen::Vector3d& half, const Eigen::Vector3d& a,
                                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d v0 = a - centre, v1 = b - centre, v2 = c - centre;
  const Eigen::Vector3d e[3] = {v1 - v0, v2 - v1, v0 - v2};
  // 9 axes: unit box axis x edge.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(i).cross(e[j]);
      const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
      const double r = half.x() * std::abs(axis.x()) + half.y() * std::abs(axis.y()) +
                       half.z() * std::abs(axis.z());
      const double mn = std::min({p0, p1, p2}), mx = std::max({p0, p1, p2});
      if (mn > r || mx < -r) return false;
    }
  }
  // 3 box axes: the triangle's bounding box against the box.
  for (int i = 0; i < 3; ++i) {
    const double mn = std::min({v0[i], v1[i], v2[i]}), mx = std::max({v0[i], v1[i], v2[i]});
    if (mn > half[i] || mx < -half[i]) return false;
  }
  // The triangle's plane.
  const Eigen::Vector3d n = e[0].cross(e[1]);
  const double d = n.dot(v0);
  const double r =
      half.x() * std::abs(n.x()) + half.y() * std::abs(n.y()) + half.z() * std::abs(n.z());
  return std::abs(d) <= r;
}

}  // namespace csqmi::sim::detail
