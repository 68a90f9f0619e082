// Tests of the collision checker's private parts (modules/planning/src: collision_shape.hpp,
// fcl_body.hpp, obstacle_lookup.hpp), each against an oracle written here:
//  - row spans: membership of densely sampled points of the row in the shape, by closed form
//    (sphere, cylinder, yawed box slabs) and by the distance to the capsule's segment;
//  - key ranges: every cell's overlap with the box, measured per cell;
//  - the obstacle lookup: the map's own cell state and FreeVolume::contains, over windows and
//    over the hash path of large ranges;
//  - FclBody: closed-form overlap of an axis-aligned box with a sphere, a vertical cylinder and a
//    yawed box, and for capsules the minimum over the segment of the distance to the box (convex
//    along it: golden-section search).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "collision_shape.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/planning/collision.hpp"
#include "fcl_body.hpp"
#include "obstacle_lookup.hpp"
#include "test_support.hpp"

namespace {

using csqmi::RobotPose;
using csqmi::mapping::CellState;
using csqmi::mapping::MapConfig;
using csqmi::mapping::OccupancyMap;
using csqmi::mapping::VoxelKey;
using csqmi::planning::BodyShape;
using csqmi::planning::FreeVolume;
using csqmi::planning::RobotKind;
using csqmi::planning::RobotModel;
using csqmi::test::uniform;
using Vec3 = Eigen::Vector3d;
namespace cd = csqmi::planning::collision_detail;

constexpr double kPi = 3.14159265358979323846;

/// A body shape and what the oracle knows of it (from the model fields, not from the Shape).
struct TestBody {
  cd::Shape shape;
  BodyShape kind;  // sphere, cylinder or box; capsule when is_capsule
  bool is_capsule = false;
  Vec3 c, p0, p1;      // centre; capsule axis end points
  double r, hx, hy;    // inflated radius, box half extents
  double yaw, z0, z1;  // prisms: yaw and z extent
};

RobotModel randomRobot(std::mt19937_64& g, int which) {
  constexpr BodyShape kShapes[5] = {BodyShape::kBox, BodyShape::kCylinder, BodyShape::kSphere,
                                    BodyShape::kCylinder, BodyShape::kBox};
  RobotModel rm = which < 2 ? RobotModel::ground(0.5) : RobotModel::aerial();
  auto& b = rm.body;
  b.shape = kShapes[which];
  b.radius_m = uniform(g, 0.05, 0.4);
  b.length_m = uniform(g, 0.1, 0.8);
  b.width_m = uniform(g, 0.1, 0.8);
  b.margin_m = uniform(g, 0.0, 0.08);
  b.height_m = uniform(g, 0.2, 0.6);
  b.clearance_m = uniform(g, 0.0, 0.1);
  return rm;
}

/// A placed body (which = 0..4: ground box, ground cylinder, aerial sphere, aerial cylinder,
/// aerial box) or (which = 5) a capsule, some with degenerate or axis-aligned axes.
TestBody randomBody(std::mt19937_64& g, int which) {
  TestBody t{};
  const Vec3 c(uniform(g, -3, 3), uniform(g, -3, 3), uniform(g, -2, 2));
  if (which == 5) {
    Vec3 a(uniform(g, -0.7, 0.7), uniform(g, -0.7, 0.7), uniform(g, -0.7, 0.7));
    const int special = static_cast<int>(uniform(g, 0, 5));
    if (special == 0) a = Vec3::Zero();           // a sphere
    if (special == 1) a = Vec3(a.x(), 0.0, 0.0);  // along x: the same distance along a row
    if (special == 2) a = Vec3(0.0, 0.0, a.z());  // vertical
    t.is_capsule = true;
    t.p0 = c - a;
    t.p1 = c + a;
    t.r = uniform(g, 0.05, 0.4);
    t.shape = cd::capsule(t.p0, t.p1, t.r);
    t.c = c;
    return t;
  }
  const RobotModel rm = randomRobot(g, which);
  const RobotPose pose(c.x(), c.y(), c.z(), uniform(g, -kPi, kPi));
  const auto& b = rm.body;
  t.shape = cd::placeBody(rm, pose);
  t.kind = b.shape;
  t.c = c;
  t.r = b.radius_m + b.margin_m;
  t.hx = 0.5 * b.length_m + b.margin_m;
  t.hy = 0.5 * b.width_m + b.margin_m;
  t.yaw = pose.yaw_rad;
  if (rm.kind == RobotKind::kGround) {
    t.z0 = c.z() + b.clearance_m - b.margin_m;
    t.z1 = c.z() + b.height_m + b.margin_m;
  } else {
    t.z0 = c.z() - 0.5 * b.height_m - b.margin_m;
    t.z1 = c.z() + 0.5 * b.height_m + b.margin_m;
  }
  return t;
}

/// Distance from p to the segment [a, b].
double segmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

/// Is (x, y, z) inside the body grown by `grow`? Prisms ignore z and a box grows its two slabs
/// (rowSpan's contract).
bool rowMember(const TestBody& t, double x, double y, double z, double grow) {
  if (t.is_capsule) return segmentDistance(Vec3(x, y, z), t.p0, t.p1) <= t.r + grow;
  const double dx = x - t.c.x(), dy = y - t.c.y();
  if (t.kind == BodyShape::kSphere) return Vec3(dx, dy, z - t.c.z()).norm() <= t.r + grow;
  if (t.kind == BodyShape::kCylinder) return std::hypot(dx, dy) <= t.r + grow;
  const double u = std::cos(t.yaw) * dx + std::sin(t.yaw) * dy;
  const double v = -std::sin(t.yaw) * dx + std::cos(t.yaw) * dy;
  return std::abs(u) <= t.hx + grow && std::abs(v) <= t.hy + grow;
}

/// Distance from p to the box [lo, hi] (0 inside).
double boxDistance(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return (p - p.cwiseMax(lo).cwiseMin(hi)).norm();
}

/// Signed separation of the body and the box [lo, hi]: > 0 apart, < 0 overlapping (for prisms
/// the largest separation over the separating axes, an exact sign but not a distance).
double separation(const TestBody& t, const Vec3& lo, const Vec3& hi) {
  if (t.is_capsule) {
    // The distance to a convex set is convex along the segment: golden-section search.
    auto f = [&](double s) { return boxDistance(t.p0 + s * (t.p1 - t.p0), lo, hi); };
    double a = 0, b = 1;
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int i = 0; i < 200; ++i) {
      const double m1 = b - phi * (b - a), m2 = a + phi * (b - a);
      if (f(m1) < f(m2)) {
        b = m2;
      } else {
        a = m1;
      }
    }
    return std::min({f(a), f(b), f(0.0), f(1.0)}) - t.r;
  }
  if (t.kind == BodyShape::kSphere) return boxDistance(t.c, lo, hi) - t.r;
  const double sz = std::max(lo.z() - t.z1, t.z0 - hi.z());
  if (t.kind == BodyShape::kCylinder) {
    const Vec3 c2(t.c.x(), t.c.y(), 0.0);
    return std::max(sz, boxDistance(c2, Vec3(lo.x(), lo.y(), 0), Vec3(hi.x(), hi.y(), 0)) - t.r);
  }
  // Yawed rectangle vs axis-aligned rectangle: separating axes x, y, u, v.
  const double ux = std::cos(t.yaw), uy = std::sin(t.yaw), vx = -uy, vy = ux;
  const double ex = 0.5 * (hi.x() - lo.x()), ey = 0.5 * (hi.y() - lo.y());
  const double sx = 0.5 * (lo.x() + hi.x()) - t.c.x(), sy = 0.5 * (lo.y() + hi.y()) - t.c.y();
  double s = sz;
  s = std::max(s, std::abs(sx) - ex - std::abs(ux) * t.hx - std::abs(vx) * t.hy);
  s = std::max(s, std::abs(sy) - ey - std::abs(uy) * t.hx - std::abs(vy) * t.hy);
  s = std::max(s, std::abs(sx * ux + sy * uy) - t.hx - ex * std::abs(ux) - ey * std::abs(uy));
  s = std::max(s, std::abs(sx * vx + sy * vy) - t.hy - ex * std::abs(vx) - ey * std::abs(vy));
  return s;
}

}  // namespace

TEST_CASE("collision parts: row spans agree with point membership", "[collision][parts]") {
  std::mt19937_64 g(501);
  int rows = 0, crossing = 0, mismatches = 0;
  for (int i = 0; i < 3000; ++i) {
    const TestBody t = randomBody(g, i % 6);
    const double grow = (i / 6) % 3 == 0 ? 0.0 : uniform(g, 0.0, 0.2);
    const double reach = 0.7;
    const double py = t.c.y() + uniform(g, -reach, reach), pz = t.c.z() + uniform(g, -reach, reach);
    double x0 = 0, x1 = 0;
    const bool any = cd::rowSpan(t.shape, py, pz, grow, &x0, &x1);
    ++rows;
    crossing += any;
    // 2001 points over the row across the whole body; the span's ends may go either way within
    // 1e-9.
    for (int k = 0; k <= 2000; ++k) {
      const double x = t.c.x() - 2.2 + 4.4 * k / 2000.0;
      const bool in = rowMember(t, x, py, pz, grow);
      const bool in_span = any && x >= x0 && x <= x1;
      const bool near_end = any && (std::abs(x - x0) < 1e-9 || std::abs(x - x1) < 1e-9);
      if (in != in_span && !near_end) ++mismatches;
    }
  }
  INFO(rows << " rows, " << crossing << " crossing the body");
  CHECK(mismatches == 0);
  CHECK(crossing > rows / 4);
  CHECK(crossing < rows * 3 / 4);
}

TEST_CASE("collision parts: exact distances agree with membership", "[collision][parts]") {
  std::mt19937_64 g(502);
  int mismatches = 0;
  for (int i = 0; i < 20000; ++i) {
    const TestBody t = randomBody(g, i % 6);
    const Vec3 p = t.c + Vec3(uniform(g, -1, 1), uniform(g, -1, 1), uniform(g, -1, 1));
    const bool round = t.is_capsule || t.kind == BodyShape::kSphere;
    const double d = round ? cd::roundDistance(t.shape, p.x(), p.y(), p.z())
                           : cd::footprintDistance(t.shape, p.x(), p.y());
    // Exact signed distances (prisms: to the footprint, in the plane).
    double want;
    if (t.is_capsule) {
      want = segmentDistance(p, t.p0, t.p1) - t.r;
    } else if (t.kind == BodyShape::kSphere) {
      want = (p - t.c).norm() - t.r;
    } else if (t.kind == BodyShape::kCylinder) {
      want = std::hypot(p.x() - t.c.x(), p.y() - t.c.y()) - t.r;
    } else {
      const double dx = p.x() - t.c.x(), dy = p.y() - t.c.y();
      const double u = std::cos(t.yaw) * dx + std::sin(t.yaw) * dy;
      const double v = -std::sin(t.yaw) * dx + std::cos(t.yaw) * dy;
      const double qu = std::abs(u) - t.hx, qv = std::abs(v) - t.hy;
      want =
          qu <= 0 && qv <= 0 ? std::max(qu, qv) : std::hypot(std::max(qu, 0.0), std::max(qv, 0.0));
    }
    if (std::abs(d - want) > 1e-9) ++mismatches;
  }
  CHECK(mismatches == 0);
}

TEST_CASE("collision parts: key ranges hold the cells overlapping the box", "[collision][parts]") {
  std::mt19937_64 g(503);
  int mismatches = 0, on_faces = 0;
  for (int i = 0; i < 5000; ++i) {
    const double res = i % 2 == 0 ? 0.1 : 0.07;
    Vec3 lo(uniform(g, -5, 5), uniform(g, -5, 5), uniform(g, -5, 5));
    Vec3 hi = lo + Vec3(uniform(g, 0.01, 1), uniform(g, 0.01, 1), uniform(g, 0.01, 1));
    if (i % 4 == 1) {
      // Faces on cell faces: touching cells are left out.
      lo = (lo / res).array().round().matrix() * res;
      hi = (hi / res).array().round().matrix() * res + Vec3::Constant(res);
      ++on_faces;
    }
    const cd::KeyRange k = cd::keyRangeOf(Eigen::AlignedBox3d(lo, hi), 1.0 / res);
    for (int a = 0; a < 3; ++a) {
      // Every cell j near the box: its overlap with [lo, hi] on this axis decides, except within
      // 1e-9 m of the contact slack (1e-7 m).
      const auto j0 = static_cast<int64_t>(std::floor(lo[a] / res)) - 2;
      const auto j1 = static_cast<int64_t>(std::floor(hi[a] / res)) + 2;
      for (int64_t j = j0; j <= j1; ++j) {
        const double overlap = std::min((j + 1) * res, hi[a]) - std::max(j * res, lo[a]);
        if (std::abs(overlap - cd::kContactSlack_m) < 1e-9) continue;
        const bool want = overlap > cd::kContactSlack_m;
        const bool got = j >= k.lo[a] && j <= k.hi[a];
        if (want != got) ++mismatches;
      }
    }
  }
  CHECK(on_faces > 1000);
  CHECK(mismatches == 0);
}

TEST_CASE("collision parts: the obstacle lookup reads the map and the free volume",
          "[collision][parts]") {
  MapConfig cfg;
  cfg.resolution_m = 0.1;
  OccupancyMap map(cfg);
  std::mt19937_64 g(504);
  // Known cells in a region (free, occupied, and cells left unknown), more unknown around it.
  const float free_lo = map.logOddsParams().min, occ_lo = map.logOddsParams().max;
  for (int z = -10; z < 14; ++z)
    for (int y = -30; y < 25; ++y)
      for (int x = -40; x < 35; ++x) {
        const double u = uniform(g, 0, 1);
        if (u < 0.6) map.setLogOdds(VoxelKey(x, y, z), free_lo);
        if (u >= 0.6 && u < 0.8) map.setLogOdds(VoxelKey(x, y, z), occ_lo);
      }
  FreeVolume fv(0.1);
  auto randomInt = [&](double lo, double hi) {
    return static_cast<int>(std::floor(uniform(g, lo, hi)));
  };
  for (int i = 0; i < 400; ++i)
    fv.addCell(VoxelKey(randomInt(-45, 40), randomInt(-35, 30), randomInt(-12, 16)));
  fv.addBody(RobotModel::aerial(), RobotPose(0.3, -0.4, 0.2, 0.0));
  const FreeVolume empty(0.1);
  int window = 0, hashed = 0, checked = 0, mismatches = 0, occupied = 0, unknown = 0;
  for (int i = 0; i < 300; ++i) {
    // Small ranges use the block window, large ones (over 256 blocks) the map's hash.
    const bool large = i % 3 == 0;
    cd::KeyRange r{};
    for (int a = 0; a < 3; ++a) {
      constexpr int kRegionLo[3] = {-40, -30, -10}, kRegionHi[3] = {35, 25, 14};
      r.lo[a] = randomInt(kRegionLo[a] - 8, kRegionHi[a] - 4);
      r.hi[a] = r.lo[a] + (large ? randomInt(50, 90) : randomInt(0, 12));
    }
    const int64_t blocks = ((r.hi[0] >> 3) - (r.lo[0] >> 3) + 1) *
                           ((r.hi[1] >> 3) - (r.lo[1] >> 3) + 1) *
                           ((r.hi[2] >> 3) - (r.lo[2] >> 3) + 1);
    (blocks <= cd::kMaxWindowBlocks ? window : hashed) += 1;
    const bool unknown_is_obstacle = i % 2 == 0;
    const FreeVolume* f = i % 5 == 4 ? &empty : &fv;
    const cd::ObstacleLookup lookup(map, f, unknown_is_obstacle, r);
    for (int s = 0; s < 400; ++s) {
      const VoxelKey k(randomInt(r.lo[0], r.hi[0] + 1), randomInt(r.lo[1], r.hi[1] + 1),
                       randomInt(r.lo[2], r.hi[2] + 1));
      const CellState st = map.state(k);
      int want = cd::kNotObstacle;
      if (st == CellState::kOccupied) want = cd::kOccupiedCell;
      if (st == CellState::kUnknown && unknown_is_obstacle) want = cd::kUnknownCell;
      if (f->contains(k)) want = cd::kNotObstacle;
      const int got = lookup.classify(k);
      ++checked;
      occupied += got == cd::kOccupiedCell;
      unknown += got == cd::kUnknownCell;
      if (got != want) ++mismatches;
    }
  }
  INFO(window << " window ranges, " << hashed << " hashed, " << checked << " cells");
  CHECK(window > 50);
  CHECK(hashed > 50);
  CHECK(occupied > checked / 20);
  CHECK(unknown > checked / 20);
  CHECK(mismatches == 0);
}

TEST_CASE("collision parts: FclBody agrees with closed-form box overlaps", "[collision][parts]") {
  std::mt19937_64 g(505);
  int tests = 0, hits = 0, decided = 0, mismatches = 0, near_contact = 0;
  for (int i = 0; i < 30000; ++i) {
    const TestBody t = randomBody(g, i % 6);
    if (t.is_capsule && (t.p1 - t.p0).norm() < 1e-9) continue;  // the checker's are never points
    const cd::FclBody body(t.shape);
    const Vec3 size(uniform(g, 0.02, 0.4), uniform(g, 0.02, 0.4), uniform(g, 0.02, 0.4));
    Vec3 dir(uniform(g, -1, 1), uniform(g, -1, 1), uniform(g, -1, 1));
    dir.normalize();
    // The box centred at c + s dir: overlapping at s = 0 (it holds the body's centre), apart at
    // s = 3. Half the boxes anywhere between, half 1e-5 to 1e-3 m off the contact along dir
    // (bisection on the oracle's sign).
    auto loAt = [&](double s) -> Vec3 { return t.c + s * dir - 0.5 * size; };
    double s = uniform(g, 0.0, 2.0);
    if ((i / 6) % 2 == 1) {
      double in = 0.0, out = 3.0;
      for (int k = 0; k < 80; ++k) {
        const double m = 0.5 * (in + out);
        if (separation(t, loAt(m), loAt(m) + size) < 0) {
          in = m;
        } else {
          out = m;
        }
      }
      s = out + (uniform(g, 0, 1) < 0.5 ? -1 : 1) * std::pow(10.0, uniform(g, -5, -3));
      ++near_contact;
    }
    const Vec3 lo = loAt(s), hi = lo + size;
    const double sep = separation(t, lo, hi);
    ++tests;
    // FCL gets the body shrunk by 1e-7 m and solves cylinders and capsules by MPR: overlaps or
    // gaps under 1e-6 m may go either way.
    if (std::abs(sep) < 1e-6) continue;
    ++decided;
    const bool got = body.intersects(lo, hi);
    hits += got;
    if (got != (sep < 0)) ++mismatches;
  }
  INFO(tests << " boxes (" << near_contact << " near contact), " << decided << " decided, " << hits
             << " intersecting");
  CHECK(hits > decided / 5);
  CHECK(hits < decided * 4 / 5);
  CHECK(mismatches == 0);
}
