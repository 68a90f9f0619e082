#pragma once
// Private: the collision checker's body shapes, pure geometry (no map, no FCL): the inflated body
// placed at a pose, its bounds, exact signed distances, and the x-spans of a row of cell centres
// inside it. collision.hpp states the body placement and the tie rule these implement.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "csqmi/core/robot_model.hpp"
#include "csqmi/mapping/voxel_key.hpp"
#include "csqmi/planning/robot.hpp"

namespace csqmi::planning::collision_detail {

// Touching is free: FCL's shape is shrunk by this much, and cells overlapping the body's bounds
// by less are left out of the key range, so that a body whose face lies on a cell face (a floor
// cell under a body with clearance_m == margin_m) reliably does not collide despite rounding.
// Far below kCollisionTieTolerance_m.
inline constexpr double kContactSlack_m = 1e-7;

/// A convex body in the world: a vertical prism (cylinder, or box yawed about +z) spanning
/// [cz - hz, cz + hz], or a round body: a sphere, or a capsule (the sweep of a sphere along the
/// segment centre +- half axis).
struct Shape {
  enum class Kind { kSphere, kCylinder, kBox, kCapsule };
  Kind kind = Kind::kSphere;
  double cx = 0, cy = 0, cz = 0;  // centre
  double r = 0;                   // sphere / cylinder / capsule radius
  double hx = 0, hy = 0;          // box half extents along the body's x, y
  double hz = 0;                  // half height of the world bounds (sphere: r)
  double cos_yaw = 1, sin_yaw = 0;
  double ax = 0, ay = 0, az = 0;  // capsule: half axis
  [[nodiscard]] bool isPrism() const { return kind == Kind::kCylinder || kind == Kind::kBox; }
};
using Kind = Shape::Kind;

/// The inflated body at `pose`, grown by `extra_h` metres more horizontally and `extra_v`
/// vertically (a sphere by their hypotenuse).
[[nodiscard]] Shape placeBody(const RobotModel& robot, const RobotPose& pose, double extra_h = 0.0,
                              double extra_v = 0.0);

/// The capsule whose axis runs from p0 to p1: the exact sweep of a sphere of radius r.
[[nodiscard]] Shape capsule(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r);

/// Largest horizontal distance of a point of the inflated body from the base's vertical axis,
/// for bodies whose set changes when they yaw (boxes); 0 for cylinders and spheres.
[[nodiscard]] double rotationRadius(const RobotModel& robot);

/// Half extents of the shape's world AABB in x and y.
inline void halfExtentsXY(const Shape& s, double* ex, double* ey) {
  if (s.kind == Kind::kBox) {
    const double c = std::abs(s.cos_yaw), sn = std::abs(s.sin_yaw);
    *ex = c * s.hx + sn * s.hy;
    *ey = sn * s.hx + c * s.hy;
  } else if (s.kind == Kind::kCapsule) {
    *ex = std::abs(s.ax) + s.r;
    *ey = std::abs(s.ay) + s.r;
  } else {
    *ex = *ey = s.r;
  }
}

/// World axis-aligned bounds of the shape.
[[nodiscard]] inline Eigen::AlignedBox3d shapeBounds(const Shape& s) {
  double ex, ey;
  halfExtentsXY(s, &ex, &ey);
  return {Eigen::Vector3d(s.cx - ex, s.cy - ey, s.cz - s.hz),
          Eigen::Vector3d(s.cx + ex, s.cy + ey, s.cz + s.hz)};
}

/// Exact signed distance from (px, py) to a prism's footprint (negative inside).
[[nodiscard]] inline double footprintDistance(const Shape& s, double px, double py) {
  const double dx = px - s.cx, dy = py - s.cy;
  if (s.kind == Kind::kCylinder) return std::sqrt(dx * dx + dy * dy) - s.r;
  const double qx = std::abs(s.cos_yaw * dx + s.sin_yaw * dy) - s.hx;
  const double qy = std::abs(-s.sin_yaw * dx + s.cos_yaw * dy) - s.hy;
  const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0);
  return std::sqrt(ox * ox + oy * oy) + std::min(std::max(qx, qy), 0.0);
}

/// Exact signed distance from a point to a sphere or a capsule.
[[nodiscard]] inline double roundDistance(const Shape& s, double px, double py, double pz) {
  double dx = px - s.cx, dy = py - s.cy, dz = pz - s.cz;
  if (s.kind == Kind::kCapsule) {
    // Closest point of the axis: centre + t * half axis, t in [-1, 1].
    const double aa = s.ax * s.ax + s.ay * s.ay + s.az * s.az;
    const double t =
        aa > 0.0 ? std::clamp((dx * s.ax + dy * s.ay + dz * s.az) / aa, -1.0, 1.0) : 0.0;
    dx -= t * s.ax;
    dy -= t * s.ay;
    dz -= t * s.az;
  }
  return std::sqrt(dx * dx + dy * dy + dz * dz) - s.r;
}

/// Interval of t with |a t + b| <= h (false when empty; all t when a is 0 and |b| <= h).
inline bool slab(double a, double b, double h, double* t0, double* t1) {
  if (std::abs(a) < 1e-12) {
    *t0 = -std::numeric_limits<double>::infinity();
    *t1 = std::numeric_limits<double>::infinity();
    return std::abs(b) <= h;
  }
  *t0 = (-h - b) / a;
  *t1 = (h - b) / a;
  if (*t0 > *t1) std::swap(*t0, *t1);
  return true;
}

/// x-interval of the points (x, py, pz) within `rr` of the capsule's axis: the hull of the two end
/// spheres' intervals and that of the finite cylinder between them (their union is the convex
/// capsule's interval).
bool capsuleRowSpan(const Shape& s, double rr, double py, double pz, double* x0, double* x1);

/// World x-interval of the points (x, py, pz) inside the shape grown by `grow` (pz does not
/// matter for prisms; a box grows its two slabs, a superset of the rounded rectangle). False when
/// empty.
inline bool rowSpan(const Shape& s, double py, double pz, double grow, double* x0, double* x1) {
  const double dy = py - s.cy;
  if (s.kind == Kind::kCapsule) return capsuleRowSpan(s, s.r + grow, py, pz, x0, x1);
  if (s.kind == Kind::kBox) {
    // |u . (p - c)| <= hx and |v . (p - c)| <= hy with u = (cos, sin), v = (-sin, cos).
    double a0, a1, b0, b1;
    if (!slab(s.cos_yaw, s.sin_yaw * dy, s.hx + grow, &a0, &a1)) return false;
    if (!slab(-s.sin_yaw, s.cos_yaw * dy, s.hy + grow, &b0, &b1)) return false;
    *x0 = s.cx + std::max(a0, b0);
    *x1 = s.cx + std::min(a1, b1);
    return *x0 <= *x1;
  }
  const double rr = s.r + grow;
  double q = rr * rr - dy * dy;
  if (s.kind == Kind::kSphere) q -= (pz - s.cz) * (pz - s.cz);
  if (q < 0.0) return false;
  const double w = std::sqrt(q);
  *x0 = s.cx - w;
  *x1 = s.cx + w;
  return true;
}

/// Indices i in [lo, hi] whose cell centre (i + 0.5) res lies in [x0, x1] (i0 > i1 when none).
inline void centreIndices(double x0, double x1, double inv_res, int64_t lo, int64_t hi, int64_t* i0,
                          int64_t* i1) {
  constexpr double kLim = 4.0 * mapping::kKeyLimit;
  const double a = std::clamp(x0 * inv_res - 0.5, -kLim, kLim);
  const double b = std::clamp(x1 * inv_res - 0.5, -kLim, kLim);
  *i0 = std::max(lo, -mapping::fastFloor(-a));  // ceil
  *i1 = std::min(hi, mapping::fastFloor(b));
}

/// Visits the cells of one row (fixed y, z) of the key range whose centre is within `outer` of
/// the shape, in increasing x: inside(x) for centres inside it (the cell surely overlaps the
/// body), shell(x) for the others. The row's spans give the inside cells and the candidates
/// without a distance per cell; `distance(x)` is evaluated only for the candidates outside the
/// inside span. Stops and returns true as soon as inside() does.
template <class Distance, class Inside, class Shell>
bool forEachRowCell(const Shape& s, double py, double pz, double inv_res, int64_t lo, int64_t hi,
                    double outer, Distance&& distance, Inside&& inside, Shell&& shell) {
  double c0, c1;
  if (!rowSpan(s, py, pz, outer, &c0, &c1)) return false;
  int64_t ca, cb;
  centreIndices(c0, c1, inv_res, lo, hi, &ca, &cb);
  if (ca > cb) return false;
  int64_t ia = cb + 1, ib = cb;  // empty unless the row crosses the shape itself
  double i0, i1;
  if (rowSpan(s, py, pz, 0.0, &i0, &i1)) centreIndices(i0, i1, inv_res, ca, cb, &ia, &ib);
  for (int64_t x = ca; x <= cb; ++x) {
    const auto xi = static_cast<int32_t>(x);
    if (x < ia || x > ib) {
      const double d = distance(xi);
      if (d > outer) continue;  // the whole cell is outside the body
      if (d > 0.0) {
        shell(xi);
        continue;
      }
    }
    if (inside(xi)) return true;
  }
  return false;
}

}  // namespace csqmi::planning::collision_detail
