#include "csqmi/planning/collision.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/detail/gjk_solver_libccd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"

namespace csqmi::planning {

namespace {

using mapping::BlockKey;
using mapping::BlockView;
using mapping::kBlockBits;
using mapping::kBlockEdge;
using mapping::kKeyLimit;
using mapping::OccupancyMap;
using mapping::VoxelKey;

// Touching is free: FCL's shape is shrunk by this much, and cells overlapping the body's bounds
// by less are left out of the key range, so that a body whose face lies on a cell face (a floor
// cell under a body with clearance_m == margin_m) reliably does not collide despite rounding.
// Far below kCollisionTieTolerance_m.
constexpr double kContactSlack_m = 1e-7;
// FreeVolume::addBody adds the cells within this distance of the body: more than the checker's
// slack plus FCL's rounding, so the checker never reports a cell of the robot's own start.
constexpr double kFreeVolumeSlack_m = 1e-5;
// A motion whose refinement needs more body checks than this is answered invalid (it grazes an
// obstacle at a clearance of micrometres over a long stretch).
constexpr int kMaxMotionChecks = 65536;
// Exact ground sweeps are cut into pieces this long so that their bounding boxes stay tight.
constexpr double kSweepChunk_m = 1.0;
// Below this planar distance a ground motion is a pure turn (robot.cpp's kTinyMove).
constexpr double kTinyMove_m = 1e-9;
// Largest block window (blocks) fetched up front for one query; larger queries use the hash.
constexpr int kMaxWindowBlocks = 256;

// ---------------------------------------------------------------------------------------------
// Geometry.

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
Shape placeBody(const RobotModel& robot, const RobotPose& pose, double extra_h = 0.0,
                double extra_v = 0.0) {
  const RobotBody& b = robot.body;
  if (b.shape == BodyShape::kSphere) extra_h = std::hypot(extra_h, extra_v);
  const double m = b.margin_m + extra_h;
  const double mv = b.margin_m + extra_v;
  Shape s;
  s.kind = b.shape == BodyShape::kBox
               ? Kind::kBox
               : (b.shape == BodyShape::kCylinder ? Kind::kCylinder : Kind::kSphere);
  s.cx = pose.x;
  s.cy = pose.y;
  s.cos_yaw = std::cos(pose.yaw_rad);
  s.sin_yaw = std::sin(pose.yaw_rad);
  s.r = b.radius_m + m;
  s.hx = 0.5 * b.length_m + m;
  s.hy = 0.5 * b.width_m + m;
  if (robot.kind == RobotKind::kGround) {
    // The base sits on the floor: the body spans clearance .. height above it (robot.hpp).
    const double z_lo = pose.z + b.clearance_m - mv;
    const double z_hi = pose.z + b.height_m + mv;
    s.cz = 0.5 * (z_lo + z_hi);
    s.hz = 0.5 * (z_hi - z_lo);
  } else {
    s.cz = pose.z;
    s.hz = s.kind == Kind::kSphere ? s.r : 0.5 * b.height_m + mv;
  }
  return s;
}

/// Half extents of the shape's world AABB in x and y.
void halfExtentsXY(const Shape& s, double* ex, double* ey) {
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

Eigen::AlignedBox3d shapeBounds(const Shape& s) {
  double ex, ey;
  halfExtentsXY(s, &ex, &ey);
  return {Eigen::Vector3d(s.cx - ex, s.cy - ey, s.cz - s.hz),
          Eigen::Vector3d(s.cx + ex, s.cy + ey, s.cz + s.hz)};
}

/// Exact signed distance from (px, py) to a prism's footprint (negative inside).
double footprintDistance(const Shape& s, double px, double py) {
  const double dx = px - s.cx, dy = py - s.cy;
  if (s.kind == Kind::kCylinder) return std::sqrt(dx * dx + dy * dy) - s.r;
  const double qx = std::abs(s.cos_yaw * dx + s.sin_yaw * dy) - s.hx;
  const double qy = std::abs(-s.sin_yaw * dx + s.cos_yaw * dy) - s.hy;
  const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0);
  return std::sqrt(ox * ox + oy * oy) + std::min(std::max(qx, qy), 0.0);
}

bool slab(double a, double b, double h, double* t0, double* t1);

/// The capsule whose axis runs from p0 to p1: the exact sweep of a sphere of radius r.
Shape capsule(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r) {
  Shape s;
  s.kind = Kind::kCapsule;
  const Eigen::Vector3d c = 0.5 * (p0 + p1), a = 0.5 * (p1 - p0);
  s.cx = c.x();
  s.cy = c.y();
  s.cz = c.z();
  s.ax = a.x();
  s.ay = a.y();
  s.az = a.z();
  s.r = r;
  s.hz = std::abs(a.z()) + r;
  return s;
}

/// Exact signed distance from a point to a sphere or a capsule.
double roundDistance(const Shape& s, double px, double py, double pz) {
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

/// x-interval of the points (x, py, pz) within `rr` of the point (ex, ey, ez).
bool sphereRowSpan(double ex, double ey, double ez, double rr, double py, double pz, double* x0,
                   double* x1) {
  const double q = rr * rr - (py - ey) * (py - ey) - (pz - ez) * (pz - ez);
  if (q < 0.0) return false;
  const double w = std::sqrt(q);
  *x0 = ex - w;
  *x1 = ex + w;
  return true;
}

/// x-interval of the points (x, py, pz) within `rr` of the capsule's axis: the hull of the two end
/// spheres' intervals and that of the finite cylinder between them (their union is the convex
/// capsule's interval).
bool capsuleRowSpan(const Shape& s, double rr, double py, double pz, double* x0, double* x1) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto take = [&](double a, double b) {
    lo = std::min(lo, a);
    hi = std::max(hi, b);
  };
  double a, b;
  const Eigen::Vector3d p0(s.cx - s.ax, s.cy - s.ay, s.cz - s.az);
  if (sphereRowSpan(p0.x(), p0.y(), p0.z(), rr, py, pz, &a, &b)) take(a, b);
  if (sphereRowSpan(s.cx + s.ax, s.cy + s.ay, s.cz + s.az, rr, py, pz, &a, &b)) take(a, b);
  const Eigen::Vector3d d(2 * s.ax, 2 * s.ay, 2 * s.az);
  const double len = d.norm();
  if (len > 1e-12) {
    // w = P(x) - p0 = (t, by, bz), t = x - p0.x; along the axis: s(t) = t ux + k.
    const Eigen::Vector3d u = d / len;
    const double by = py - p0.y(), bz = pz - p0.z();
    const double k = by * u.y() + bz * u.z();
    // Perpendicular distance^2 = t^2 (1 - ux^2) - 2 t ux k + by^2 + bz^2 - k^2 <= rr^2.
    const double A = 1.0 - u.x() * u.x(), B = -2.0 * u.x() * k;
    const double C = by * by + bz * bz - k * k - rr * rr;
    double c0 = -std::numeric_limits<double>::infinity(), c1 = -c0;
    bool ok = true;
    if (A < 1e-12) {
      ok = C <= 0.0;  // axis along x: the same distance along the whole row
    } else {
      const double disc = B * B - 4.0 * A * C;
      ok = disc >= 0.0;
      if (ok) {
        const double sq = std::sqrt(disc);
        c0 = (-B - sq) / (2.0 * A);
        c1 = (-B + sq) / (2.0 * A);
      }
    }
    double s0, s1;  // 0 <= t ux + k <= len
    if (ok && slab(u.x(), k - 0.5 * len, 0.5 * len, &s0, &s1)) {
      const double t0 = std::max(c0, s0), t1 = std::min(c1, s1);
      if (t0 <= t1) take(p0.x() + t0, p0.x() + t1);
    }
  }
  *x0 = lo;
  *x1 = hi;
  return lo <= hi;
}

/// Interval of t with |a t + b| <= h (false when empty; all t when a is 0 and |b| <= h).
bool slab(double a, double b, double h, double* t0, double* t1) {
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

/// World x-interval of the points (x, py, pz) inside the shape grown by `grow` (pz does not
/// matter for prisms; a box grows its two slabs, a superset of the rounded rectangle). False when
/// empty.
bool rowSpan(const Shape& s, double py, double pz, double grow, double* x0, double* x1) {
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
void centreIndices(double x0, double x1, double inv_res, int64_t lo, int64_t hi, int64_t* i0,
                   int64_t* i1) {
  constexpr double kLim = 4.0 * kKeyLimit;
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

const fcl::detail::GJKSolver_libccd<double>& fclSolver() {
  static const fcl::detail::GJKSolver_libccd<double> solver;
  return solver;
}

/// The body as an FCL shape (shrunk by kContactSlack_m), tested against axis-aligned boxes with the
/// narrowphase solver directly: fcl::collide on CollisionObjects costs far more per call
/// (measured).
class FclBody {
 public:
  explicit FclBody(const Shape& s)
      : kind_(s.kind),
        sphere_(s.r - kContactSlack_m),
        cylinder_(s.r - kContactSlack_m, 2.0 * (s.hz - kContactSlack_m)),
        box_(2.0 * (s.hx - kContactSlack_m), 2.0 * (s.hy - kContactSlack_m),
             2.0 * (s.hz - kContactSlack_m)),
        capsule_(s.r - kContactSlack_m, 2.0 * std::sqrt(s.ax * s.ax + s.ay * s.ay + s.az * s.az)) {
    tf_.setIdentity();
    tf_.translation() = Eigen::Vector3d(s.cx, s.cy, s.cz);
    if (kind_ == Kind::kBox) {
      tf_.linear() << s.cos_yaw, -s.sin_yaw, 0.0, s.sin_yaw, s.cos_yaw, 0.0, 0.0, 0.0, 1.0;
    } else if (kind_ == Kind::kCapsule) {
      // FCL's capsule lies along its local z.
      tf_.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(),
                                                        Eigen::Vector3d(s.ax, s.ay, s.az))
                         .toRotationMatrix();
    }
  }
  /// True when the (shrunk) body intersects the box [lo, hi].
  [[nodiscard]] bool intersects(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
    const fcl::Boxd cell(hi - lo);
    fcl::Transform3d tf_cell = fcl::Transform3d::Identity();
    tf_cell.translation() = 0.5 * (lo + hi);
    const auto& solver = fclSolver();
    switch (kind_) {
      case Kind::kSphere:
        return solver.shapeIntersect(sphere_, tf_, cell, tf_cell, nullptr);
      case Kind::kCylinder:
        return solver.shapeIntersect(cylinder_, tf_, cell, tf_cell, nullptr);
      case Kind::kBox:
        return solver.shapeIntersect(box_, tf_, cell, tf_cell, nullptr);
      case Kind::kCapsule:
        return solver.shapeIntersect(capsule_, tf_, cell, tf_cell, nullptr);
    }
    return true;
  }

 private:
  Kind kind_;
  fcl::Sphered sphere_;
  fcl::Cylinderd cylinder_;
  fcl::Boxd box_;
  fcl::Capsuled capsule_;
  fcl::Transform3d tf_;
};

/// Inclusive key range of the cells that overlap `box` by more than kContactSlack_m on every
/// axis (cells that only touch it are left out).
struct KeyRange {
  int64_t lo[3], hi[3];
  [[nodiscard]] bool insideKeyLimits() const {
    for (int i = 0; i < 3; ++i)
      if (lo[i] < -kKeyLimit || hi[i] >= kKeyLimit) return false;
    return true;
  }
  /// Clips to the valid keys; false when nothing is left.
  bool clip() {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::max<int64_t>(lo[i], -kKeyLimit);
      hi[i] = std::min<int64_t>(hi[i], kKeyLimit - 1);
      if (lo[i] > hi[i]) return false;
    }
    return true;
  }
};

KeyRange keyRangeOf(const Eigen::AlignedBox3d& box, double inv_res) {
  KeyRange k;
  constexpr double kLim = 4.0 * kKeyLimit;  // keeps the int64 conversion defined for wild poses
  for (int i = 0; i < 3; ++i) {
    // Cell j spans [j res, (j + 1) res]: the first with (j + 1) res > min + slack, the last with
    // j res < max - slack.
    const double a = std::clamp((box.min()[i] + kContactSlack_m) * inv_res, -kLim, kLim);
    const double b = std::clamp((box.max()[i] - kContactSlack_m) * inv_res, -kLim, kLim);
    k.lo[i] = mapping::fastFloor(a);
    k.hi[i] = -mapping::fastFloor(-b) - 1;  // ceil(b) - 1
  }
  return k;
}

// ---------------------------------------------------------------------------------------------
// The broadphase: obstacle cells of the map.

/// A few elements on the stack, more on the heap.
template <class T, size_t N>
class SmallVec {
 public:
  void push_back(const T& v) {
    if (n_ < N) {
      a_[n_] = v;
    } else {
      heap_.push_back(v);
    }
    ++n_;
  }
  [[nodiscard]] size_t size() const { return n_; }
  [[nodiscard]] const T& operator[](size_t i) const { return i < N ? a_[i] : heap_[i - N]; }
  [[nodiscard]] T& operator[](size_t i) { return i < N ? a_[i] : heap_[i - N]; }

 private:
  std::array<T, N> a_;
  std::vector<T> heap_;
  size_t n_ = 0;
};

enum : int { kNotObstacle = 0, kOccupiedCell = 1, kUnknownCell = 2 };

/// Reads cell states over one query's key range: the blocks of the range are fetched once (map
/// and free volume), so each cell costs an index computation. One per query, on the stack.
class ObstacleLookup {
 public:
  ObstacleLookup(const OccupancyMap& map, const FreeVolume* fv, bool unknown_is_obstacle,
                 const KeyRange& range)
      : map_(map),
        fv_(fv != nullptr && !fv->empty() ? fv : nullptr),
        unknown_is_obstacle_(unknown_is_obstacle),
        occupied_(map.logOddsParams().occupied) {
    for (int i = 0; i < 3; ++i) {
      b0_[i] = static_cast<int32_t>(range.lo[i] >> kBlockBits);
      nb_[i] = static_cast<int32_t>((range.hi[i] >> kBlockBits) - b0_[i] + 1);
    }
    const int64_t n = int64_t{nb_[0]} * nb_[1] * nb_[2];
    window_ = n <= kMaxWindowBlocks;
    if (!window_) return;
    int i = 0;
    for (int32_t bz = 0; bz < nb_[2]; ++bz)
      for (int32_t by = 0; by < nb_[1]; ++by)
        for (int32_t bx = 0; bx < nb_[0]; ++bx, ++i) {
          const BlockKey bk{b0_[0] + bx, b0_[1] + by, b0_[2] + bz};
          blocks_[i] = cellsOf(map_.findBlock(bk));
          if (fv_ != nullptr) masks_[i] = fv_->findBlock(mapping::packBlockKey(bk));
        }
  }

  /// kNotObstacle, kOccupiedCell or kUnknownCell. `k` must be a valid key inside the range.
  [[nodiscard]] int classify(const VoxelKey& k) const {
    const int cell = mapping::cellIndexInBlock(k);
    const float* b;
    const FreeVolume::BlockMask* mask = nullptr;
    if (window_) {
      const int i = windowIndex(k);
      b = blocks_[i];
      if (fv_ != nullptr) mask = masks_[i];
    } else {
      b = cellsOf(map_.findBlock(mapping::blockOf(k)));
      if (fv_ != nullptr) mask = fv_->findBlock(mapping::packBlockKey(mapping::blockOf(k)));
    }
    int cls;
    const float v = b != nullptr ? b[cell] : std::numeric_limits<float>::quiet_NaN();
    if (mapping::isKnownLogOdds(v)) {
      if (!(v > occupied_)) return kNotObstacle;
      cls = kOccupiedCell;
    } else {
      if (!unknown_is_obstacle_) return kNotObstacle;
      cls = kUnknownCell;
    }
    // The robot's own volume is free by definition (issue 6, item 5).
    if (mask != nullptr && (((*mask)[cell >> 6] >> (cell & 63)) & 1u)) return kNotObstacle;
    return cls;
  }

 private:
  static const float* cellsOf(BlockView v) { return v ? v.cells() : nullptr; }
  [[nodiscard]] int windowIndex(const VoxelKey& k) const {
    const int32_t bx = (k.x >> kBlockBits) - b0_[0];
    const int32_t by = (k.y >> kBlockBits) - b0_[1];
    const int32_t bz = (k.z >> kBlockBits) - b0_[2];
    return (bz * nb_[1] + by) * nb_[0] + bx;
  }

  const OccupancyMap& map_;
  const FreeVolume* fv_;
  bool unknown_is_obstacle_;
  float occupied_;
  int32_t b0_[3];
  int32_t nb_[3];
  bool window_ = false;
  // The log-odds of each block of the window (BlockView::cells), nullptr where the map holds no
  // block: a plain array, left uninitialised beyond the window (a query builds one).
  std::array<const float*, kMaxWindowBlocks> blocks_;
  std::array<const FreeVolume::BlockMask*, kMaxWindowBlocks> masks_;
};

CollisionStatus statusOf(int cls) {
  return cls == kOccupiedCell ? CollisionStatus::kOccupied : CollisionStatus::kUnknown;
}

/// Everything a query needs; built per call on the stack.
struct Query {
  const OccupancyMap& map;
  const FreeVolume* fv;
  bool unknown_is_obstacle;
  double res;
  double inv_res;
};

// Plain aggregates (no default member initializers): SmallVec's inline array stays uninitialized.
struct Column {
  int32_t x, y;
};
struct Cell {
  int32_t x, y, z;
};
struct Run {  // obstacle columns x0..x1 of row y (prism), or cells x0..x1 of row (y, z) (sphere)
  int32_t x0, x1, y0, y1, z;
  bool used;
};

/// Merges runs of one row with equal x-extent in consecutive rows into rectangles, in place;
/// calls test(run) for each resulting rectangle until it returns true.
template <class Test>
bool forEachMergedRect(SmallVec<Run, 64>& runs, Test&& test) {
  for (size_t i = 0; i < runs.size(); ++i) {
    if (runs[i].used) continue;
    Run rect = runs[i];
    runs[i].used = true;
    // Runs are in row order (y ascending within z): a later run of the next row may extend it.
    for (size_t j = i + 1; j < runs.size(); ++j) {
      const Run& r = runs[j];
      if (r.z > rect.z || (r.z == rect.z && r.y0 > rect.y1 + 1)) break;
      if (r.used || r.z != rect.z) continue;
      if (r.y0 == rect.y1 + 1 && r.x0 == rect.x0 && r.x1 == rect.x1) {
        rect.y1 = r.y0;
        runs[j].used = true;
      }
    }
    if (test(rect)) return true;
  }
  return false;
}

/// Vertical prism body: the question per column is 2D (every cell in the key range overlaps the
/// body's z-interval by more than the contact slack), so a column is decided by its square against
/// the footprint.
bool prismCollides(const Query& q, const Shape& s, const KeyRange& range,
                   const ObstacleLookup& lookup, CollisionReport* report) {
  const double res = q.res, half = 0.5 * res;
  const double outer = half * std::sqrt(2.0) + kCollisionTieTolerance_m;
  const auto z0 = static_cast<int32_t>(range.lo[2]), z1 = static_cast<int32_t>(range.hi[2]);
  SmallVec<Column, 128> shell;  // columns neither surely inside nor surely outside
  for (auto y = static_cast<int32_t>(range.lo[1]); y <= range.hi[1]; ++y) {
    const double py = (y + 0.5) * res;
    const bool hit = forEachRowCell(
        s, py, 0.0, q.inv_res, range.lo[0], range.hi[0], outer,
        [&](int32_t x) { return footprintDistance(s, (x + 0.5) * res, py); },
        [&](int32_t x) {
          // The square's centre is inside the footprint: any obstacle cell of the column collides.
          for (int32_t z = z0; z <= z1; ++z) {
            const int cls = lookup.classify(VoxelKey(x, y, z));
            if (cls == kNotObstacle) continue;
            if (report != nullptr) *report = {statusOf(cls), VoxelKey(x, y, z)};
            return true;
          }
          return false;
        },
        [&](int32_t x) {
          shell.push_back({x, y});
        });
    if (hit) return true;
  }
  if (shell.size() == 0) return false;
  // Shell columns holding an obstacle, merged into runs along x, then rectangles along y.
  auto firstObstacle = [&](int32_t x, int32_t y, int* cls) -> int32_t {
    for (int32_t z = z0; z <= z1; ++z) {
      *cls = lookup.classify(VoxelKey(x, y, z));
      if (*cls != kNotObstacle) return z;
    }
    return z1 + 1;
  };
  SmallVec<Run, 64> runs;
  for (size_t i = 0; i < shell.size(); ++i) {
    const Column c = shell[i];
    int cls;
    if (firstObstacle(c.x, c.y, &cls) > z1) continue;
    const size_t n = runs.size();
    if (n > 0 && runs[n - 1].y0 == c.y && runs[n - 1].x1 + 1 == c.x) {
      runs[n - 1].x1 = c.x;
    } else {
      runs.push_back({c.x, c.x, c.y, c.y, 0, false});
    }
  }
  if (runs.size() == 0) return false;
  const FclBody body(s);
  // The footprint test is 2D: FCL gets the merged columns clipped to the middle half of the
  // body's z-interval, which every obstacle cell of these columns overlaps in z.
  const double zb_lo = s.cz - 0.5 * s.hz, zb_hi = s.cz + 0.5 * s.hz;
  auto rectBox = [&](int32_t x0, int32_t x1, int32_t y0, int32_t y1, Eigen::Vector3d* lo,
                     Eigen::Vector3d* hi) {
    *lo = Eigen::Vector3d(x0 * res, y0 * res, zb_lo);
    *hi = Eigen::Vector3d((x1 + 1) * res, (y1 + 1) * res, zb_hi);
  };
  return forEachMergedRect(runs, [&](const Run& r) {
    Eigen::Vector3d lo, hi;
    rectBox(r.x0, r.x1, r.y0, r.y1, &lo, &hi);
    if (!body.intersects(lo, hi)) return false;
    if (report == nullptr) return true;
    // Name a colliding cell: the first column of the rectangle that collides on its own (a
    // merged box and its columns can only disagree at a tie; then any column will do).
    std::optional<CollisionReport> any;
    for (int32_t y = r.y0; y <= r.y1; ++y)
      for (int32_t x = r.x0; x <= r.x1; ++x) {
        int cls;
        const int32_t z = firstObstacle(x, y, &cls);
        if (z > z1) continue;
        const CollisionReport rep{statusOf(cls), VoxelKey(x, y, z)};
        if (!any) any = rep;
        rectBox(x, x, y, y, &lo, &hi);
        if (body.intersects(lo, hi)) {
          *report = rep;
          return true;
        }
      }
    *report = *any;
    return true;
  });
}

/// Round body (sphere, capsule): cells classified in 3D by their centre's distance to it.
bool roundCollides(const Query& q, const Shape& s, const KeyRange& range,
                   const ObstacleLookup& lookup, CollisionReport* report) {
  const double res = q.res, half = 0.5 * res;
  const double outer = half * std::sqrt(3.0) + kCollisionTieTolerance_m;
  SmallVec<Cell, 512> shell;
  for (auto z = static_cast<int32_t>(range.lo[2]); z <= range.hi[2]; ++z) {
    const double pz = (z + 0.5) * res;
    for (auto y = static_cast<int32_t>(range.lo[1]); y <= range.hi[1]; ++y) {
      const double py = (y + 0.5) * res;
      const bool hit = forEachRowCell(
          s, py, pz, q.inv_res, range.lo[0], range.hi[0], outer,
          [&](int32_t x) { return roundDistance(s, (x + 0.5) * res, py, pz); },
          [&](int32_t x) {
            const int cls = lookup.classify(VoxelKey(x, y, z));
            if (cls == kNotObstacle) return false;
            if (report != nullptr) *report = {statusOf(cls), VoxelKey(x, y, z)};
            return true;
          },
          [&](int32_t x) {
            shell.push_back({x, y, z});
          });
      if (hit) return true;
    }
  }
  SmallVec<Run, 64> runs;
  for (size_t i = 0; i < shell.size(); ++i) {
    const Cell k = shell[i];
    if (lookup.classify(VoxelKey(k.x, k.y, k.z)) == kNotObstacle) continue;
    const size_t n = runs.size();
    if (n > 0 && runs[n - 1].z == k.z && runs[n - 1].y0 == k.y && runs[n - 1].x1 + 1 == k.x) {
      runs[n - 1].x1 = k.x;
    } else {
      runs.push_back({k.x, k.x, k.y, k.y, k.z, false});
    }
  }
  if (runs.size() == 0) return false;
  const FclBody body(s);
  return forEachMergedRect(runs, [&](const Run& r) {
    Eigen::Vector3d lo(r.x0 * res, r.y0 * res, r.z * res);
    Eigen::Vector3d hi((r.x1 + 1) * res, (r.y1 + 1) * res, (r.z + 1) * res);
    if (!body.intersects(lo, hi)) return false;
    if (report == nullptr) return true;
    std::optional<CollisionReport> any;
    for (int32_t y = r.y0; y <= r.y1; ++y)
      for (int32_t x = r.x0; x <= r.x1; ++x) {
        const VoxelKey k(x, y, r.z);
        const int cls = lookup.classify(k);
        if (cls == kNotObstacle) continue;
        const CollisionReport rep{statusOf(cls), k};
        if (!any) any = rep;
        if (body.intersects(Eigen::Vector3d(x * res, y * res, r.z * res),
                            Eigen::Vector3d((x + 1) * res, (y + 1) * res, (r.z + 1) * res))) {
          *report = rep;
          return true;
        }
      }
    *report = *any;
    return true;
  });
}

/// True when the shape touches an obstacle cell; names one in `report` when given.
bool shapeCollides(const Query& q, const Shape& s, CollisionReport* report) {
  KeyRange range = keyRangeOf(shapeBounds(s), q.inv_res);
  if (!range.insideKeyLimits()) {
    // Cells beyond the key range cannot be stored: they are unknown.
    if (q.unknown_is_obstacle) {
      if (report != nullptr) {
        KeyRange c = range;
        c.clip();
        *report = {CollisionStatus::kUnknown,
                   VoxelKey(static_cast<int32_t>(c.lo[0]), static_cast<int32_t>(c.lo[1]),
                            static_cast<int32_t>(c.lo[2]))};
      }
      return true;
    }
    if (!range.clip()) return false;
  }
  const ObstacleLookup lookup(q.map, q.fv, q.unknown_is_obstacle, range);
  return s.isPrism() ? prismCollides(q, s, range, lookup, report)
                     : roundCollides(q, s, range, lookup, report);
}

bool isFinitePose(const RobotPose& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.yaw_rad);
}

/// Largest horizontal distance of a point of the inflated body from the base's vertical axis,
/// for bodies whose set changes when they yaw (boxes); 0 for cylinders and spheres.
double rotationRadius(const RobotModel& robot) {
  if (robot.body.shape != BodyShape::kBox) return 0.0;
  const Shape s = placeBody(robot, RobotPose());
  return std::hypot(s.hx, s.hy);
}

/// The continuous motion pose(t) = p0 + t (p1 - p0), yaw0 + t dyaw, t in [0, 1], endpoints
/// excluded (the caller checks them): pieces over which no body point travels more than `step`,
/// each checked as the body at its midpoint inflated by the farthest any point gets from there
/// (horizontally: planar translation plus arc at the rotation radius; vertically: the climb, so a
/// planar motion is not inflated into the floor); a piece that touches an obstacle is halved
/// until a pose collides or the inflation is below the tie tolerance.
bool sweepFree(const Query& q, const RobotModel& robot, const RobotPose& p0,
               const Eigen::Vector3d& dp, double dyaw, double step, int* checks) {
  const double travel_h = dp.head<2>().norm() + rotationRadius(robot) * std::abs(dyaw);
  const double travel_v = std::abs(dp.z());
  const double travel = travel_h + travel_v;
  if (!(travel > 1e-12)) return true;
  if (dp.norm() <= kTinyMove_m && rotationRadius(robot) > 0.0) {
    // A turn on the spot sweeps a part of the disc of the farthest corner: when the disc (a
    // cylinder over the body's height) is free, so is the whole turn.
    Shape disc = placeBody(robot, p0);
    disc.kind = Kind::kCylinder;
    disc.r = rotationRadius(robot);
    if (!shapeCollides(q, disc, nullptr)) return true;
  }
  auto poseAt = [&](double t) {
    return RobotPose(p0.x + t * dp.x(), p0.y + t * dp.y(), p0.z + t * dp.z(),
                     p0.yaw_rad + t * dyaw);
  };
  const auto pieces = static_cast<int64_t>(std::ceil(travel / step));
  struct Piece {
    double t0, t1;
  };
  std::array<Piece, 128> stack;
  for (int64_t i = 0; i < pieces; ++i) {
    int top = 0;
    stack[top++] = {static_cast<double>(i) / pieces, static_cast<double>(i + 1) / pieces};
    while (top > 0) {
      const Piece p = stack[--top];
      const double tm = 0.5 * (p.t0 + p.t1);
      const double reach_h = 0.5 * travel_h * (p.t1 - p.t0);
      const double reach_v = 0.5 * travel_v * (p.t1 - p.t0);
      const double reach = std::hypot(reach_h, reach_v);
      if (++*checks > kMaxMotionChecks) return false;
      const RobotPose pm = poseAt(tm);
      if (!shapeCollides(q, placeBody(robot, pm, reach_h, reach_v), nullptr)) continue;
      if (shapeCollides(q, placeBody(robot, pm), nullptr)) return false;
      if (reach <= kCollisionTieTolerance_m) continue;  // any contact in here is a tie
      if (top + 2 > static_cast<int>(stack.size())) return false;
      stack[top++] = {tm, p.t1};
      stack[top++] = {p.t0, tm};
    }
  }
  return true;
}

/// A sphere body moving from a to b: its exact sweep is a capsule (cut into pieces so that their
/// bounding boxes stay tight; the yaw does not move a sphere).
bool sphereSweepFree(const Query& q, const RobotModel& robot, const RobotPose& a,
                     const RobotPose& b) {
  const Eigen::Vector3d pa = a.position(), d = b.position() - a.position();
  const double r = placeBody(robot, a).r;
  const auto chunks = static_cast<int64_t>(std::max(1.0, std::ceil(d.norm() / kSweepChunk_m)));
  for (int64_t i = 0; i < chunks; ++i) {
    const Eigen::Vector3d p0 = pa + d * (static_cast<double>(i) / chunks);
    const Eigen::Vector3d p1 = pa + d * (static_cast<double>(i + 1) / chunks);
    if (shapeCollides(q, capsule(p0, p1, r), nullptr)) return false;
  }
  return true;
}

/// Ground drive from (a.x, a.y) to (b.x, b.y) at height z with heading `h` (the direction of
/// travel): its exact swept volume. A box moving along its own x axis sweeps a longer box; a
/// cylinder sweeps a stadium prism = cylinder at each end plus a box between them.
bool groundDriveFree(const Query& q, const RobotModel& robot, const RobotPose& a,
                     const RobotPose& b, double h) {
  const double d = std::hypot(b.x - a.x, b.y - a.y);
  const double ux = (b.x - a.x) / d, uy = (b.y - a.y) / d;
  const auto chunks = static_cast<int64_t>(std::max(1.0, std::ceil(d / kSweepChunk_m)));
  for (int64_t i = 0; i < chunks; ++i) {
    const double s0 = d * i / chunks, s1 = d * (i + 1) / chunks;
    const double sm = 0.5 * (s0 + s1);
    Shape s = placeBody(robot, RobotPose(a.x + sm * ux, a.y + sm * uy, a.z, h));
    if (s.kind == Kind::kBox) {
      s.hx += 0.5 * (s1 - s0);
    } else {  // cylinder: the rectangle between the two end discs
      s.kind = Kind::kBox;
      s.hx = 0.5 * (s1 - s0);
      s.hy = s.r;
    }
    if (shapeCollides(q, s, nullptr)) return false;
  }
  return true;  // the end cylinders are the endpoint poses, checked by the caller
}

}  // namespace

// ---------------------------------------------------------------------------------------------

const char* toString(CollisionStatus s) {
  switch (s) {
    case CollisionStatus::kFree:
      return "free";
    case CollisionStatus::kOccupied:
      return "occupied";
    case CollisionStatus::kUnknown:
      return "unknown";
  }
  return "?";
}

void CollisionConfig::validate() const {
  Validator v("CollisionConfig");
  v.check(std::isfinite(motion_step_fraction) && motion_step_fraction > 0.0 &&
              motion_step_fraction <= 1.0,
          "motion_step_fraction", "must lie in (0, 1]");
  v.throwIfInvalid();
}

// ---- FreeVolume ----

FreeVolume::FreeVolume(double resolution_m) : resolution_m_(resolution_m) {
  if (!(std::isfinite(resolution_m) && resolution_m > 0.0)) {
    std::ostringstream os;
    os << "FreeVolume: resolution_m must be positive and finite (got " << resolution_m << ")";
    throw InvalidArgument(os.str());
  }
}

void FreeVolume::addCell(const mapping::VoxelKey& k) {
  if (!mapping::isValidKey(k)) {
    std::ostringstream os;
    os << "FreeVolume::addCell: key (" << k.x << ", " << k.y << ", " << k.z
       << ") is outside the key range";
    throw OutOfRange(os.str());
  }
  const uint64_t bk = mapping::packBlockKey(mapping::blockOf(k));
  auto it = blocks_.find(bk);
  if (it == blocks_.end()) it = blocks_.emplace(bk, BlockMask{}).first;
  const int cell = mapping::cellIndexInBlock(k);
  uint64_t& word = it->second[cell >> 6];
  const uint64_t bit = uint64_t{1} << (cell & 63);
  if ((word & bit) == 0) {
    word |= bit;
    ++size_;
  }
}

bool FreeVolume::contains(const mapping::VoxelKey& k) const {
  if (!mapping::isValidKey(k)) return false;
  const BlockMask* m = findBlock(mapping::packBlockKey(mapping::blockOf(k)));
  if (m == nullptr) return false;
  const int cell = mapping::cellIndexInBlock(k);
  return (((*m)[cell >> 6] >> (cell & 63)) & 1u) != 0;
}

const FreeVolume::BlockMask* FreeVolume::findBlock(uint64_t packed_block_key) const {
  const auto it = blocks_.find(packed_block_key);
  return it == blocks_.end() ? nullptr : &it->second;
}

void FreeVolume::clear() {
  blocks_.clear();
  size_ = 0;
}

void FreeVolume::addBody(const RobotModel& robot, const RobotPose& pose) {
  robot.validate();
  if (!isFinitePose(pose)) throw InvalidArgument("FreeVolume::addBody: the pose is not finite");
  const Shape s = placeBody(robot, pose, kFreeVolumeSlack_m, kFreeVolumeSlack_m);
  const double res = resolution_m_, half = 0.5 * res;
  KeyRange range = keyRangeOf(shapeBounds(s), 1.0 / res);
  if (!range.insideKeyLimits()) {
    throw OutOfRange("FreeVolume::addBody: the body reaches outside the key range");
  }
  const FclBody body(s);
  // The same classification as the checker: centre inside = overlap, farther than the half
  // diagonal = none, FCL for the shell in between.
  for (auto z = static_cast<int32_t>(range.lo[2]); z <= range.hi[2]; ++z)
    for (auto y = static_cast<int32_t>(range.lo[1]); y <= range.hi[1]; ++y)
      for (auto x = static_cast<int32_t>(range.lo[0]); x <= range.hi[0]; ++x) {
        const double px = (x + 0.5) * res, py = (y + 0.5) * res, pz = (z + 0.5) * res;
        double d, outer;
        Eigen::Vector3d lo(x * res, y * res, z * res), hi = lo + Eigen::Vector3d::Constant(res);
        if (s.isPrism()) {
          d = footprintDistance(s, px, py);
          outer = half * std::sqrt(2.0) + kCollisionTieTolerance_m;
          // z overlap holds for every cell of the range: test the column square in 2D.
          lo.z() = s.cz - 0.5 * s.hz;
          hi.z() = s.cz + 0.5 * s.hz;
        } else {
          d = roundDistance(s, px, py, pz);
          outer = half * std::sqrt(3.0) + kCollisionTieTolerance_m;
        }
        if (d > outer) continue;
        if (d <= 0.0 || body.intersects(lo, hi)) addCell(VoxelKey(x, y, z));
      }
}

// ---- CollisionChecker ----

CollisionChecker::CollisionChecker(const mapping::OccupancyMap& map, const RobotModel& robot,
                                   CollisionConfig config, const FreeVolume* free_volume)
    : map_(map), robot_(robot), config_(config), free_volume_(free_volume) {
  robot_.validate();
  config_.validate();
  if (free_volume_ != nullptr &&
      std::abs(free_volume_->resolution() - map_.resolution()) > 1e-12 * map_.resolution()) {
    std::ostringstream os;
    os << "CollisionChecker: the free volume's resolution " << free_volume_->resolution()
       << " m differs from the map's " << map_.resolution() << " m";
    throw InvalidArgument(os.str());
  }
}

CollisionReport CollisionChecker::check(const RobotPose& pose) const {
  if (!isFinitePose(pose)) throw InvalidArgument("CollisionChecker::check: the pose is not finite");
  const Query q{map_, free_volume_, config_.unknown_is_obstacle, map_.resolution(),
                1.0 / map_.resolution()};
  CollisionReport report;
  if (!shapeCollides(q, placeBody(robot_, pose), &report)) return {};
  return report;
}

bool CollisionChecker::isValid(const RobotPose& pose) const {
  if (!isFinitePose(pose)) return false;
  const Query q{map_, free_volume_, config_.unknown_is_obstacle, map_.resolution(),
                1.0 / map_.resolution()};
  return !shapeCollides(q, placeBody(robot_, pose), nullptr);
}

bool CollisionChecker::isMotionValid(const RobotPose& a, const RobotPose& b) const {
  if (!isFinitePose(a) || !isFinitePose(b)) return false;
  const Query q{map_, free_volume_, config_.unknown_is_obstacle, map_.resolution(),
                1.0 / map_.resolution()};
  const double step = config_.motion_step_fraction * map_.resolution();
  auto poseFree = [&](const RobotPose& p) {
    return !shapeCollides(q, placeBody(robot_, p), nullptr);
  };
  int checks = 0;
  const double d_xy = std::hypot(b.x - a.x, b.y - a.y);
  if (robot_.kind == RobotKind::kGround && d_xy > kTinyMove_m) {
    // Turn in place to face b, then drive straight keeping that heading (robot.hpp).
    const double h = std::atan2(b.y - a.y, b.x - a.x);
    const RobotPose end(b.x, b.y, b.z, h);
    if (!poseFree(a) || !poseFree(end)) return false;
    if (!sweepFree(q, robot_, a, Eigen::Vector3d::Zero(), angleDiff(a.yaw_rad, h), step, &checks))
      return false;
    const RobotPose start(a.x, a.y, a.z, h);
    if (std::abs(b.z - a.z) <= kTinyMove_m) return groundDriveFree(q, robot_, start, end, h);
    return sweepFree(q, robot_, start, end.position() - start.position(), 0.0, step, &checks);
  }
  // Aerial motion, or a ground turn on the spot: position linear, yaw along the shortest arc.
  if (!poseFree(a) || !poseFree(b)) return false;
  if (robot_.body.shape == BodyShape::kSphere) {
    if ((b.position() - a.position()).norm() <= kTinyMove_m) return true;
    return sphereSweepFree(q, robot_, a, b);
  }
  return sweepFree(q, robot_, a, b.position() - a.position(), angleDiff(a.yaw_rad, b.yaw_rad), step,
                   &checks);
}

Eigen::AlignedBox3d CollisionChecker::bodyBounds(const RobotPose& pose) const {
  return shapeBounds(placeBody(robot_, pose));
}

}  // namespace csqmi::planning
