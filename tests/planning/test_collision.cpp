// Collision checker tests (issue 6, item 5) against independent oracles: a closed-form cube/shape
// overlap test written here (sphere: clamped distance; vertical cylinder: 2D clamped distance and a
// z interval; yawed box: 2D separating axes and a z interval), a dense brute-force sweep of the
// motion model, and FCL's own fcl::OcTree over a liboctomap copy of the map.
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/planning/collision.hpp"
#include "test_support.hpp"
#ifdef CSQMI_TEST_HAVE_IO
#include "csqmi/io/map_export.hpp"
#endif

namespace {

using csqmi::RobotPose;
using csqmi::mapping::CellState;
using csqmi::mapping::MapConfig;
using csqmi::mapping::OccupancyMap;
using csqmi::mapping::VoxelKey;
using csqmi::planning::BodyShape;
using csqmi::planning::CollisionChecker;
using csqmi::planning::CollisionConfig;
using csqmi::planning::CollisionReport;
using csqmi::planning::CollisionStatus;
using csqmi::planning::FreeVolume;
using csqmi::planning::RobotKind;
using csqmi::planning::RobotModel;
using csqmi::test::uniform;

constexpr double kPi = 3.14159265358979323846;
// The checker's stated tie tolerance: overlaps shallower than it may go either way.
constexpr double kTie = 1e-6;
// Touching is free: the oracle's "really overlaps" grows the body by this (a shrink of 1e-8 m).
constexpr double kTouch = -1e-8;

// ---------------------------------------------------------------------------------------------
// The oracle: the inflated body placed from the RobotModel fields as robot.hpp describes it, and a
// closed-form overlap test of a closed cube with it.

struct OracleBody {
  BodyShape shape;
  double cx, cy, cz;  // centre (cz: sphere only)
  double z_lo, z_hi;  // prisms
  double r, hx, hy;   // radius; box half extents
  double yaw;
};

OracleBody oracleBody(const RobotModel& rm, const RobotPose& p) {
  const auto& b = rm.body;
  OracleBody o{};
  o.shape = b.shape;
  o.cx = p.x;
  o.cy = p.y;
  o.cz = p.z;
  o.yaw = p.yaw_rad;
  o.r = b.radius_m + b.margin_m;
  o.hx = b.length_m / 2 + b.margin_m;
  o.hy = b.width_m / 2 + b.margin_m;
  if (rm.kind == RobotKind::kGround) {
    o.z_lo = p.z + b.clearance_m - b.margin_m;
    o.z_hi = p.z + b.height_m + b.margin_m;
  } else {
    o.z_lo = p.z - b.height_m / 2 - b.margin_m;
    o.z_hi = p.z + b.height_m / 2 + b.margin_m;
  }
  return o;
}

/// Does the closed cube [lo, lo + res]^3 overlap the body grown by `delta` (shrunk if negative)?
bool cubeOverlaps(const OracleBody& b, const Eigen::Vector3d& lo, double res, double delta) {
  const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(res);
  if (b.shape == BodyShape::kSphere) {
    const Eigen::Vector3d c(b.cx, b.cy, b.cz);
    const Eigen::Vector3d q = c.cwiseMax(lo).cwiseMin(hi);
    const double r = b.r + delta;
    return (q - c).squaredNorm() <= r * r;
  }
  if (lo.z() > b.z_hi + delta || hi.z() < b.z_lo - delta) return false;
  if (b.shape == BodyShape::kCylinder) {
    const double qx = std::clamp(b.cx, lo.x(), hi.x()), qy = std::clamp(b.cy, lo.y(), hi.y());
    const double r = b.r + delta;
    return (qx - b.cx) * (qx - b.cx) + (qy - b.cy) * (qy - b.cy) <= r * r;
  }
  // Yawed rectangle vs axis-aligned square: separating axes x, y, u, v.
  const double ux = std::cos(b.yaw), uy = std::sin(b.yaw);
  const double vx = -uy, vy = ux;
  const double hx = b.hx + delta, hy = b.hy + delta, h = res / 2;
  const double sx = lo.x() + h - b.cx, sy = lo.y() + h - b.cy;
  if (std::abs(sx) > h + std::abs(ux) * hx + std::abs(vx) * hy) return false;
  if (std::abs(sy) > h + std::abs(uy) * hx + std::abs(vy) * hy) return false;
  if (std::abs(sx * ux + sy * uy) > hx + h * (std::abs(ux) + std::abs(uy))) return false;
  if (std::abs(sx * vx + sy * vy) > hy + h * (std::abs(vx) + std::abs(vy))) return false;
  return true;
}

/// Key box around the oracle body (2 cells of slack), computed independently of the checker.
void oracleKeyBox(const OracleBody& b, double res, VoxelKey* lo, VoxelKey* hi) {
  double ex = b.r, ey = b.r, zl = b.cz - b.r, zh = b.cz + b.r;
  if (b.shape == BodyShape::kBox) ex = ey = std::hypot(b.hx, b.hy);
  if (b.shape != BodyShape::kSphere) {
    zl = b.z_lo;
    zh = b.z_hi;
  }
  *lo = VoxelKey(static_cast<int>(std::floor((b.cx - ex) / res)) - 2,
                 static_cast<int>(std::floor((b.cy - ey) / res)) - 2,
                 static_cast<int>(std::floor(zl / res)) - 2);
  *hi = VoxelKey(static_cast<int>(std::floor((b.cx + ex) / res)) + 2,
                 static_cast<int>(std::floor((b.cy + ey) / res)) + 2,
                 static_cast<int>(std::floor(zh / res)) + 2);
}

/// The obstacle rule, from the map's state of each cell.
struct ObstacleRule {
  const OccupancyMap& map;
  bool unknown_is_obstacle;
  const FreeVolume* fv;
  [[nodiscard]] bool isObstacle(const VoxelKey& k) const {
    if (fv != nullptr && fv->contains(k)) return false;
    const CellState s = map.state(k);
    return s == CellState::kOccupied || (s == CellState::kUnknown && unknown_is_obstacle);
  }
};

/// Obstacle cells (key, lower corner) of a key box.
struct ObstacleCell {
  VoxelKey key;
  Eigen::Vector3d lo;
};
std::vector<ObstacleCell> obstaclesIn(const ObstacleRule& rule, const VoxelKey& lo,
                                      const VoxelKey& hi) {
  std::vector<ObstacleCell> out;
  const double res = rule.map.resolution();
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        const VoxelKey k(x, y, z);
        if (rule.isObstacle(k)) out.push_back({k, Eigen::Vector3d(x * res, y * res, z * res)});
      }
  return out;
}

/// Brute force: does the body (grown by delta) overlap any of the obstacle cells?
bool oracleCollides(const OracleBody& b, const std::vector<ObstacleCell>& obstacles, double res,
                    double delta) {
  for (const auto& c : obstacles)
    if (cubeOverlaps(b, c.lo, res, delta)) return true;
  return false;
}

// ---------------------------------------------------------------------------------------------
// Robots and random worlds.

struct NamedRobot {
  std::string name;
  RobotModel robot;
};

std::vector<NamedRobot> testRobots() {
  std::vector<NamedRobot> out;
  out.push_back({"ground cylinder (defaults)", RobotModel::ground(0.5)});
  RobotModel gb = RobotModel::ground(0.5);
  gb.body.shape = BodyShape::kBox;
  gb.body.length_m = 0.57;
  gb.body.width_m = 0.41;
  gb.body.height_m = 0.45;
  gb.body.clearance_m = 0.07;
  gb.body.margin_m = 0.04;
  out.push_back({"ground box", gb});
  out.push_back({"aerial sphere (defaults)", RobotModel::aerial()});
  RobotModel ac = RobotModel::aerial();
  ac.body.shape = BodyShape::kCylinder;
  ac.body.radius_m = 0.23;
  ac.body.height_m = 0.17;
  ac.body.margin_m = 0.03;
  out.push_back({"aerial cylinder", ac});
  RobotModel ab = RobotModel::aerial();
  ab.body.shape = BodyShape::kBox;
  ab.body.length_m = 0.43;
  ab.body.width_m = 0.37;
  ab.body.height_m = 0.19;
  ab.body.margin_m = 0.03;
  out.push_back({"aerial box", ab});
  return out;
}

/// A random world: a region of known cells (mostly free, scattered occupied and unknown cells,
/// and small occupied or unknown blocks) inside unknown space.
struct RandomWorld {
  OccupancyMap map;
  VoxelKey lo, hi;                  // the known region
  std::vector<VoxelKey> obstacles;  // occupied or unknown cells inside the region
};

RandomWorld randomWorld(uint64_t seed, double res, const VoxelKey& origin, int nx, int ny, int nz,
                        double scatter, int cells_per_block = 1500) {
  std::mt19937_64 g(seed);
  MapConfig cfg;
  cfg.resolution_m = res;
  RandomWorld w{OccupancyMap(cfg),
                origin,
                VoxelKey(origin.x + nx - 1, origin.y + ny - 1, origin.z + nz - 1),
                {}};
  const float free_lo = w.map.logOddsParams().min, occ_lo = w.map.logOddsParams().max;
  // 0 free, 1 occupied, 2 unknown
  std::vector<int> state(static_cast<size_t>(nx) * ny * nz, 0);
  auto idx = [&](int x, int y, int z) { return (static_cast<size_t>(z) * ny + y) * nx + x; };
  std::uniform_real_distribution<double> u01(0, 1);
  for (auto& s : state) {
    const double r = u01(g);
    s = r < scatter ? 1 : (r < 2 * scatter ? 2 : 0);
  }
  const int blocks = nx * ny * nz / cells_per_block;
  for (int i = 0; i < blocks; ++i) {
    const int sx = 1 + static_cast<int>(u01(g) * 3), sy = 1 + static_cast<int>(u01(g) * 3),
              sz = 1 + static_cast<int>(u01(g) * 4);
    const int x0 = static_cast<int>(u01(g) * (nx - sx)), y0 = static_cast<int>(u01(g) * (ny - sy)),
              z0 = static_cast<int>(u01(g) * (nz - sz));
    const int v = u01(g) < 0.5 ? 1 : 2;
    for (int z = z0; z < z0 + sz; ++z)
      for (int y = y0; y < y0 + sy; ++y)
        for (int x = x0; x < x0 + sx; ++x) state[idx(x, y, z)] = v;
  }
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const VoxelKey k(origin.x + x, origin.y + y, origin.z + z);
        const int s = state[idx(x, y, z)];
        if (s == 0) w.map.setLogOdds(k, free_lo);
        if (s == 1) w.map.setLogOdds(k, occ_lo);
        if (s != 0) w.obstacles.push_back(k);
      }
  return w;
}

/// Extent of the inflated body from its centre along a horizontal direction (support function).
double horizontalExtent(const OracleBody& b, double dx, double dy) {
  if (b.shape != BodyShape::kBox) return b.r;
  const double ux = std::cos(b.yaw), uy = std::sin(b.yaw);
  return std::abs(dx * ux + dy * uy) * b.hx + std::abs(-dx * uy + dy * ux) * b.hy;
}

/// A random pose: uniform in the region (0.7 m from its border), or (near = true) with the
/// body's surface within one voxel of a random obstacle cell of the region.
RobotPose randomPose(std::mt19937_64& g, const RandomWorld& w, const RobotModel& rm, bool near) {
  const double res = w.map.resolution();
  const double yaw = uniform(g, -kPi, kPi);
  if (!near || w.obstacles.empty()) {
    const double m = 0.7;
    return RobotPose(uniform(g, w.lo.x * res + m, (w.hi.x + 1) * res - m),
                     uniform(g, w.lo.y * res + m, (w.hi.y + 1) * res - m),
                     uniform(g, w.lo.z * res + m, (w.hi.z + 1) * res - m), yaw);
  }
  const VoxelKey k =
      w.obstacles[static_cast<size_t>(uniform(g, 0, 1) * w.obstacles.size()) % w.obstacles.size()];
  const Eigen::Vector3d c = w.map.keyToCenter(k);
  const OracleBody b0 = oracleBody(rm, RobotPose(0, 0, 0, yaw));
  if (rm.body.shape == BodyShape::kSphere) {
    Eigen::Vector3d d(uniform(g, -1, 1), uniform(g, -1, 1), uniform(g, -1, 1));
    d.normalize();
    const Eigen::Vector3d p = c + d * (b0.r + uniform(g, -res, res));
    return RobotPose(p.x(), p.y(), p.z(), yaw);
  }
  const double th = uniform(g, -kPi, kPi);
  const double dx = std::cos(th), dy = std::sin(th);
  const double dist = horizontalExtent(b0, dx, dy) + uniform(g, -res, res);
  // Half of them with the cell beside the body, half near its bottom or top face.
  double z;
  const double zl = b0.z_lo, zh = b0.z_hi;  // relative to the pose's z
  if (uniform(g, 0, 1) < 0.5) {
    z = c.z() - uniform(g, zl, zh);
  } else {
    z = c.z() - (uniform(g, 0, 1) < 0.5 ? zl : zh) + uniform(g, -res, res);
  }
  const double shrink = uniform(g, 0, 1) < 0.5 ? 1.0 : uniform(g, 0.0, 1.0);
  return RobotPose(c.x() - dx * dist * shrink, c.y() - dy * dist * shrink, z, yaw);
}

struct PoseStats {
  int poses = 0, colliding = 0, missed = 0, false_alarms = 0, ties = 0, bad_reports = 0;
};

/// Checks `poses` random poses (half near obstacles) against the brute-force oracle.
PoseStats comparePoses(const RandomWorld& w, const RobotModel& rm, bool unknown_is_obstacle,
                       int poses, uint64_t seed, const FreeVolume* fv = nullptr) {
  std::mt19937_64 g(seed);
  CollisionConfig cfg;
  cfg.unknown_is_obstacle = unknown_is_obstacle;
  const CollisionChecker checker(w.map, rm, cfg, fv);
  const ObstacleRule rule{w.map, unknown_is_obstacle, fv};
  const double res = w.map.resolution();
  PoseStats st;
  for (int i = 0; i < poses; ++i) {
    const RobotPose p = randomPose(g, w, rm, i % 2 == 1);
    const OracleBody b = oracleBody(rm, p);
    VoxelKey lo, hi;
    oracleKeyBox(b, res, &lo, &hi);
    const auto obstacles = obstaclesIn(rule, lo, hi);
    const bool must = oracleCollides(b, obstacles, res, -kTie);
    const bool overlaps = oracleCollides(b, obstacles, res, kTouch);
    const bool near_tie = must != oracleCollides(b, obstacles, res, +kTie);
    const CollisionReport rep = checker.check(p);
    const bool got = rep.status != CollisionStatus::kFree;
    ++st.poses;
    st.colliding += got;
    if (must && !got) ++st.missed;
    if (!overlaps && got) ++st.false_alarms;
    if (near_tie) ++st.ties;
    if (got != !checker.isValid(p)) ++st.bad_reports;
    if (got) {
      // The named cell is an obstacle of the stated kind that touches the body.
      const CellState s = w.map.state(rep.cell);
      const bool kind_ok = rep.status == CollisionStatus::kOccupied ? s == CellState::kOccupied
                                                                    : s == CellState::kUnknown;
      const Eigen::Vector3d clo(rep.cell.x * res, rep.cell.y * res, rep.cell.z * res);
      if (!rule.isObstacle(rep.cell) || !kind_ok || !cubeOverlaps(b, clo, res, kTouch))
        ++st.bad_reports;
    }
  }
  return st;
}

void requireAgreement(const std::string& what, const PoseStats& st) {
  WARN(what << ": " << st.poses << " poses, " << st.colliding << " colliding, missed " << st.missed
            << ", false alarms " << st.false_alarms << ", ties " << st.ties << ", bad reports "
            << st.bad_reports);
  REQUIRE(st.missed == 0);
  REQUIRE(st.false_alarms == 0);
  REQUIRE(st.bad_reports == 0);
  // Both outcomes must be exercised for the comparison to mean something.
  REQUIRE(st.colliding > st.poses / 10);
  REQUIRE(st.colliding < st.poses * 9 / 10);
}

// Two worlds: 0.1 m cells near the origin, 0.07 m cells at negative keys.
RandomWorld worldA() { return randomWorld(11, 0.1, VoxelKey(-20, -20, -5), 40, 40, 25, 0.001); }
RandomWorld worldB() { return randomWorld(12, 0.07, VoxelKey(-80, -45, -30), 50, 50, 30, 0.0004); }

}  // namespace

// ---------------------------------------------------------------------------------------------

TEST_CASE("collision: a hand-worked ground cylinder against single cells", "[collision]") {
  MapConfig cfg;
  cfg.resolution_m = 0.1;
  OccupancyMap map(cfg);
  // Known free everywhere around the robot so that only the placed cell matters.
  for (int z = -3; z < 10; ++z)
    for (int y = -6; y < 6; ++y)
      for (int x = -6; x < 6; ++x) map.setLogOdds(VoxelKey(x, y, z), map.logOddsParams().min);
  // The hand-worked body: r 0.22 + 0.05 = 0.27; z in [0.05, 0.65] (clearance 0.1, height 0.6).
  const RobotModel rm = [] {
    RobotModel r = RobotModel::ground(0.5);
    r.body.clearance_m = 0.1;
    r.body.height_m = 0.6;
    return r;
  }();
  const CollisionChecker checker(map, rm);
  const RobotPose p(0, 0, 0, 0.3);
  REQUIRE(checker.isValid(p));
  struct Case {
    VoxelKey k;
    bool collides;
  };
  // Cell [0.2, 0.3] x [0, 0.1]: nearest point 0.2 < 0.27. [0.3, 0.4]: 0.3 > 0.27.
  // [0.1, 0.2]^2: nearest (0.1, 0.1) at 0.141. [0.2, 0.3]^2: nearest (0.2, 0.2) at 0.283 > 0.27,
  // inside the bounding box. z: [0, 0.1] overlaps [0.05, 0.65]; the floor [-0.1, 0] does not;
  // [0.6, 0.7] does; [0.7, 0.8] does not.
  const Case cases[] = {{{2, 0, 3}, true},  {{3, 0, 3}, false},  {{1, 1, 3}, true},
                        {{2, 2, 3}, false}, {{-3, -1, 3}, true}, {{-3, -3, 3}, false},
                        {{0, 0, 0}, true},  {{0, 0, -1}, false}, {{0, 0, 6}, true},
                        {{0, 0, 7}, false}};
  for (const auto& c : cases) {
    OccupancyMap m = map;
    m.setLogOdds(c.k, m.logOddsParams().max);
    const CollisionChecker ch(m, rm);
    const CollisionReport rep = ch.check(p);
    INFO("cell " << c.k.x << " " << c.k.y << " " << c.k.z);
    CHECK((rep.status == CollisionStatus::kOccupied) == c.collides);
    if (c.collides) CHECK(rep.cell == c.k);
  }
  // Touching is free: a box robot with clearance == margin standing on an occupied floor, its
  // front face on an occupied cell's face; 1 mm further the face overlaps the cell.
  RobotModel box = RobotModel::ground(0.5);
  box.body.shape = BodyShape::kBox;
  box.body.length_m = 0.4;  // +0.05 margin: front face at x + 0.25
  box.body.width_m = 0.3;
  box.body.clearance_m = 0.05;
  box.body.margin_m = 0.05;
  OccupancyMap floor = map;
  for (int y = -6; y < 6; ++y)
    for (int x = -6; x < 6; ++x) floor.setLogOdds(VoxelKey(x, y, -1), floor.logOddsParams().max);
  floor.setLogOdds(VoxelKey(3, 0, 2), floor.logOddsParams().max);  // x in [0.3, 0.4]
  const CollisionChecker box_checker(floor, box);
  CHECK(box_checker.isValid(RobotPose(0.05, 0.05, 0.0, 0.0)));
  CHECK(box_checker.check(RobotPose(0.051, 0.05, 0.0, 0.0)).cell == VoxelKey(3, 0, 2));
  CHECK(box_checker.check(RobotPose(0.05, 0.05, -0.001, 0.0)).cell.z == -1);
  // World bounds of the inflated body.
  const Eigen::AlignedBox3d bb = checker.bodyBounds(RobotPose(1, 2, 0.5, 0));
  CHECK(bb.min().isApprox(Eigen::Vector3d(0.73, 1.73, 0.55)));
  CHECK(bb.max().isApprox(Eigen::Vector3d(1.27, 2.27, 1.15)));
}

TEST_CASE("collision: random poses agree with the brute-force oracle, default mode",
          "[collision][oracle]") {
  const RandomWorld a = worldA(), b = worldB();
  uint64_t seed = 100;
  for (const auto& r : testRobots()) {
    requireAgreement(r.name + ", 0.1 m, unknown = obstacle",
                     comparePoses(a, r.robot, true, 1200, ++seed));
    requireAgreement(r.name + ", 0.07 m, unknown = obstacle",
                     comparePoses(b, r.robot, true, 800, ++seed));
  }
}

TEST_CASE("collision: random poses agree with the brute-force oracle, optimistic mode",
          "[collision][oracle]") {
  const RandomWorld a = worldA(), b = worldB();
  uint64_t seed = 200;
  for (const auto& r : testRobots()) {
    requireAgreement(r.name + ", 0.1 m, optimistic", comparePoses(a, r.robot, false, 1200, ++seed));
    requireAgreement(r.name + ", 0.07 m, optimistic", comparePoses(b, r.robot, false, 800, ++seed));
  }
}

TEST_CASE("collision: unknown cells collide by default, not in optimistic mode",
          "[collision][unknown]") {
  MapConfig cfg;
  cfg.resolution_m = 0.1;
  OccupancyMap map(cfg);
  for (int z = -3; z < 10; ++z)
    for (int y = -6; y < 6; ++y)
      for (int x = -6; x < 6; ++x) map.setLogOdds(VoxelKey(x, y, z), map.logOddsParams().min);
  const VoxelKey hole(1, 0, 4);
  map.eraseCell(hole);  // one unknown cell inside the body
  for (const auto& r : testRobots()) {
    INFO(r.name);
    const RobotPose p(0.05, 0.05, r.robot.kind == RobotKind::kGround ? 0.0 : 0.45, 0.2);
    CollisionConfig opt;
    opt.unknown_is_obstacle = false;
    const CollisionChecker def_checker(map, r.robot), opt_checker(map, r.robot, opt);
    const CollisionReport rep = def_checker.check(p);
    CHECK(rep.status == CollisionStatus::kUnknown);
    CHECK(rep.cell == hole);
    CHECK_FALSE(def_checker.isValid(p));
    CHECK(opt_checker.isValid(p));
    CHECK(opt_checker.check(p).status == CollisionStatus::kFree);
    // An occupied cell collides in both modes.
    OccupancyMap occ = map;
    occ.setLogOdds(hole, occ.logOddsParams().max);
    CHECK(CollisionChecker(occ, r.robot).check(p).status == CollisionStatus::kOccupied);
    CHECK(CollisionChecker(occ, r.robot, opt).check(p).status == CollisionStatus::kOccupied);
    // A free-volume cell never collides, unknown or occupied.
    FreeVolume fv(0.1);
    fv.addCell(hole);
    CHECK(CollisionChecker(map, r.robot, {}, &fv).isValid(p));
    CHECK(CollisionChecker(occ, r.robot, {}, &fv).isValid(p));
    CHECK(CollisionChecker(occ, r.robot, opt, &fv).isValid(p));
  }
}

TEST_CASE("collision: the free volume of the start frees a fresh map", "[collision][free]") {
  std::mt19937_64 g(7);
  for (const auto& r : testRobots()) {
    INFO(r.name);
    for (const double res : {0.1, 0.07}) {
      MapConfig cfg;
      cfg.resolution_m = res;
      const OccupancyMap fresh(cfg);  // nothing known
      for (int i = 0; i < 30; ++i) {
        const RobotPose start(uniform(g, -3, 3), uniform(g, -3, 3), uniform(g, -1, 2),
                              uniform(g, -kPi, kPi));
        FreeVolume fv(res);
        fv.addBody(r.robot, start);
        const CollisionChecker checker(fresh, r.robot, {}, &fv);
        REQUIRE(checker.isValid(start));
        REQUIRE(checker.isMotionValid(start, start));
        // Two voxels away the body enters unknown space.
        RobotPose moved = start;
        moved.x += 2 * res;
        const CollisionReport rep = checker.check(moved);
        REQUIRE(rep.status == CollisionStatus::kUnknown);
        REQUIRE_FALSE(fv.contains(rep.cell));
        REQUIRE_FALSE(CollisionChecker(fresh, r.robot).isValid(start));
        // The free volume holds the cells the oracle says the body overlaps (plus ties).
        const OracleBody b = oracleBody(r.robot, start);
        VoxelKey lo, hi;
        oracleKeyBox(b, res, &lo, &hi);
        size_t inside = 0;
        for (int z = lo.z; z <= hi.z; ++z)
          for (int y = lo.y; y <= hi.y; ++y)
            for (int x = lo.x; x <= hi.x; ++x) {
              const VoxelKey k(x, y, z);
              const Eigen::Vector3d clo(x * res, y * res, z * res);
              const bool strict = cubeOverlaps(b, clo, res, -kTie);
              const bool loose = cubeOverlaps(b, clo, res, 3e-5);
              const bool has = fv.contains(k);
              if (strict) REQUIRE(has);
              if (has) REQUIRE(loose);
              inside += has;
            }
        REQUIRE(inside == fv.size());
      }
    }
  }
  // A ground robot on an occupied floor: the floor cells below the clearance never collide.
  MapConfig cfg;
  OccupancyMap floor(cfg);
  for (int y = -8; y < 8; ++y)
    for (int x = -8; x < 8; ++x) floor.setLogOdds(VoxelKey(x, y, -1), floor.logOddsParams().max);
  const RobotModel ground = RobotModel::ground(0.5);
  FreeVolume fv(0.1);
  fv.addBody(ground, RobotPose(0.03, -0.02, 0.0, 1.0));
  CHECK(CollisionChecker(floor, ground, {}, &fv).isValid(RobotPose(0.03, -0.02, 0.0, 1.0)));
  CHECK_FALSE(fv.contains(VoxelKey(0, 0, -1)));
  CollisionConfig opt;
  opt.unknown_is_obstacle = false;
  CHECK(CollisionChecker(floor, ground, opt).isValid(RobotPose(0.3, 0.1, 0.0, 0.0)));
  // Bottom 0.1 m above the base: 0.01 m into the floor.
  CHECK_FALSE(CollisionChecker(floor, ground, opt).isValid(RobotPose(0.3, 0.1, -0.11, 0.0)));
}

namespace {

/// Dense poses of the motion model (independent of the checker): ground: turn in place at a to
/// face b, then drive with that heading, z linear (a pure turn to b.yaw when a, b coincide in
/// x, y); aerial: straight line, yaw along the shortest arc. No body point moves more than
/// `step` between consecutive poses.
std::vector<RobotPose> denseMotion(const RobotModel& rm, const RobotPose& a, const RobotPose& b,
                                   double step) {
  const OracleBody o = oracleBody(rm, RobotPose());
  const double rho = rm.body.shape == BodyShape::kBox ? std::hypot(o.hx, o.hy) : 0.0;
  std::vector<RobotPose> out;
  auto segment = [&](const RobotPose& p, const RobotPose& q, double dyaw) {
    const double travel = (q.position() - p.position()).norm() + rho * std::abs(dyaw);
    const int n = std::max(1, static_cast<int>(std::ceil(travel / step)));
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      out.emplace_back(p.x + t * (q.x - p.x), p.y + t * (q.y - p.y), p.z + t * (q.z - p.z),
                       p.yaw_rad + t * dyaw);
    }
  };
  const double dxy = std::hypot(b.x - a.x, b.y - a.y);
  if (rm.kind == RobotKind::kGround && dxy > 1e-9) {
    const double h = std::atan2(b.y - a.y, b.x - a.x);
    const double dyaw = std::remainder(h - a.yaw_rad, 2 * kPi);
    segment(a, a, dyaw);
    segment(RobotPose(a.x, a.y, a.z, h), RobotPose(b.x, b.y, b.z, h), 0.0);
  } else {
    segment(a, b, std::remainder(b.yaw_rad - a.yaw_rad, 2 * kPi));
  }
  return out;
}

/// A random motion of one of four kinds: 0 anywhere, 1 through the neighbourhood of an obstacle
/// (midpoint near one), 2 grazing an obstacle cell (at the midpoint the body's surface is within
/// res/20 of it, moving tangentially), 3 a turn on the spot with the cell within res/20 of the
/// circle of the body's farthest corner. Grazes are where a sampled check misses collisions.
void randomMotion(std::mt19937_64& g, const RandomWorld& w, const RobotModel& rm, int kind,
                  RobotPose* a, RobotPose* b) {
  const double res = w.map.resolution();
  const bool ground = rm.kind == RobotKind::kGround;
  if (kind <= 1) {
    const RobotPose mid = randomPose(g, w, rm, kind == 1);
    const double len = uniform(g, 0.0, 1.2);
    const double th = uniform(g, -kPi, kPi);
    const double dz = ground ? 0.0 : uniform(g, -0.4, 0.4);
    *a = RobotPose(mid.x - std::cos(th) * len / 2, mid.y - std::sin(th) * len / 2, mid.z - dz / 2,
                   uniform(g, -kPi, kPi));
    *b = RobotPose(mid.x + std::cos(th) * len / 2, mid.y + std::sin(th) * len / 2, mid.z + dz / 2,
                   uniform(g, -kPi, kPi));
    return;
  }
  const VoxelKey k =
      w.obstacles[static_cast<size_t>(uniform(g, 0, 1) * w.obstacles.size()) % w.obstacles.size()];
  const Eigen::Vector3d c = w.map.keyToCenter(k);
  // The graze is at a vertex P of the cell (a vertical edge for prisms), the body on the outside
  // along a direction o of the vertex's outward cone.
  const double h = res / 2;
  const Eigen::Vector3d sgn(uniform(g, 0, 1) < 0.5 ? -1 : 1, uniform(g, 0, 1) < 0.5 ? -1 : 1,
                            uniform(g, 0, 1) < 0.5 ? -1 : 1);
  const Eigen::Vector3d P = c + h * sgn;
  const double band = uniform(g, -res / 20, res / 20);
  const double phi = uniform(g, 0, kPi / 2);
  const Eigen::Vector2d o(sgn.x() * std::cos(phi), sgn.y() * std::sin(phi));
  if (kind == 2) {
    const double len = uniform(g, 0.1, 1.0);
    const double sign = uniform(g, 0, 1) < 0.5 ? -1.0 : 1.0;
    if (rm.body.shape == BodyShape::kSphere) {
      const Eigen::Vector3d o3 =
          Eigen::Vector3d(uniform(g, 0, 1), uniform(g, 0, 1), uniform(g, 0, 1))
              .cwiseProduct(sgn)
              .normalized();
      Eigen::Vector3d t3 = Eigen::AngleAxisd(uniform(g, -kPi, kPi), o3) * o3.unitOrthogonal();
      const Eigen::Vector3d mid = P + o3 * (oracleBody(rm, RobotPose()).r + band);
      const Eigen::Vector3d pa = mid - t3 * len / 2, pb = mid + t3 * len / 2;
      *a = RobotPose(pa.x(), pa.y(), pa.z(), uniform(g, -kPi, kPi));
      *b = RobotPose(pb.x(), pb.y(), pb.z(), uniform(g, -kPi, kPi));
      return;
    }
    const Eigen::Vector2d t(-o.y() * sign, o.x() * sign);
    const double heading = std::atan2(t.y(), t.x());
    const double yaw_mid = ground ? heading : uniform(g, -kPi, kPi);
    const double dyaw = ground ? 0.0 : uniform(g, -0.15, 0.15);
    const OracleBody ob = oracleBody(rm, RobotPose(0, 0, 0, yaw_mid));
    const Eigen::Vector2d mid = P.head<2>() + o * (horizontalExtent(ob, o.x(), o.y()) + band);
    const double z = c.z() - uniform(g, ob.z_lo, ob.z_hi);
    *a = RobotPose(mid.x() - t.x() * len / 2, mid.y() - t.y() * len / 2, z,
                   ground ? uniform(g, -kPi, kPi) : yaw_mid - dyaw);
    *b = RobotPose(mid.x() + t.x() * len / 2, mid.y() + t.y() * len / 2, z,
                   ground ? uniform(g, -kPi, kPi) : yaw_mid + dyaw);
    return;
  }
  // A turn on the spot: the farthest corner's circle passes the vertex.
  const OracleBody ob = oracleBody(rm, RobotPose());
  const double reach = rm.body.shape == BodyShape::kBox ? std::hypot(ob.hx, ob.hy) : ob.r;
  const Eigen::Vector2d p = P.head<2>() + o * (reach + band);
  const double z =
      rm.body.shape == BodyShape::kSphere ? P.z() : c.z() - uniform(g, ob.z_lo, ob.z_hi);
  const double yaw = uniform(g, -kPi, kPi);
  *a = RobotPose(p.x(), p.y(), z, yaw);
  *b = RobotPose(p.x(), p.y(), z, yaw + uniform(g, -3.1, 3.1));
}
}  // namespace

TEST_CASE("collision: motions agree with a dense brute-force sweep", "[collision][motion]") {
  // Sparser than worldA: a motion sweeps several bodies' worth of cells.
  const RandomWorld w = randomWorld(13, 0.1, VoxelKey(-20, -20, -5), 40, 40, 25, 0.0002, 4000);
  const double res = w.map.resolution();
  uint64_t seed = 300;
  for (const auto& r : testRobots()) {
    for (const bool unknown_is_obstacle : {true, false}) {
      std::mt19937_64 g(++seed);
      CollisionConfig cfg;
      cfg.unknown_is_obstacle = unknown_is_obstacle;
      const CollisionChecker checker(w.map, r.robot, cfg);
      const ObstacleRule rule{w.map, unknown_is_obstacle, nullptr};
      int motions = 0, dense_colliding = 0, missed = 0, overcautious = 0, ties = 0, grazes = 0;
      for (int i = 0; i < 400; ++i) {
        // Anywhere 15 %, near an obstacle 15 %, grazing one 35 %, turning next to one 35 %.
        const int u = i % 20;
        RobotPose a, b;
        randomMotion(g, w, r.robot, u < 3 ? 0 : (u < 6 ? 1 : (u < 13 ? 2 : 3)), &a, &b);
        const auto dense = denseMotion(r.robot, a, b, res / 40);
        Eigen::AlignedBox3d box;
        for (const auto& p : {a, b}) {
          const OracleBody o = oracleBody(r.robot, p);
          VoxelKey lo, hi;
          oracleKeyBox(o, res, &lo, &hi);
          box.extend(Eigen::Vector3d(lo.x, lo.y, lo.z));
          box.extend(Eigen::Vector3d(hi.x, hi.y, hi.z));
        }
        const auto obstacles =
            obstaclesIn(rule,
                        VoxelKey(static_cast<int>(box.min().x()), static_cast<int>(box.min().y()),
                                 static_cast<int>(box.min().z())),
                        VoxelKey(static_cast<int>(box.max().x()), static_cast<int>(box.max().y()),
                                 static_cast<int>(box.max().z())));
        bool must = false, may = false;
        for (const auto& p : dense) {
          const OracleBody o = oracleBody(r.robot, p);
          if (!may && oracleCollides(o, obstacles, res, +kTie)) may = true;
          if (may && oracleCollides(o, obstacles, res, -kTie)) {
            must = true;
            break;
          }
        }
        const bool valid = checker.isMotionValid(a, b);
        ++motions;
        dense_colliding += must;
        if (must && valid) ++missed;
        if (!may && !valid) {
          // The checker saw a collision the res/40 sweep stepped over? Sweep at res/4000: no
          // body point then moves more than 2.5e-5 m between poses, so a 2e-5 m band catches
          // every contact of the continuous motion.
          bool fine = false;
          for (const auto& p : denseMotion(r.robot, a, b, res / 4000)) {
            if (oracleCollides(oracleBody(r.robot, p), obstacles, res, 2e-5)) {
              fine = true;
              break;
            }
          }
          ++(fine ? grazes : overcautious);
        }
        if (may && !must) ++ties;
      }
      WARN(r.name << (unknown_is_obstacle ? ", unknown = obstacle" : ", optimistic") << ": "
                  << motions << " motions, " << dense_colliding
                  << " colliding in the dense sweep, missed " << missed << ", ties " << ties
                  << ", invalid by a graze between dense poses " << grazes << ", overcautious "
                  << overcautious);
      CHECK(missed == 0);
      // The checker covers the continuous motion exactly (up to ties): it is not overcautious.
      CHECK(overcautious == 0);
      REQUIRE(dense_colliding > motions / 10);
      REQUIRE(motions - dense_colliding > motions / 20);
    }
  }
}

namespace {

/// FCL's own octree over a liboctomap copy holding the same known cells (occupied at clamp max,
/// free at clamp min; unknown cells absent, which FCL treats as free).
std::shared_ptr<fcl::OcTreed> fclOctreeOf(const OccupancyMap& map) {
  auto tree = std::make_shared<octomap::OcTree>(map.resolution());
  const float occ = map.logOddsParams().occupied;
  map.forEachKnown([&](const VoxelKey& k, float v) {
    const octomap::OcTreeKey ok(static_cast<uint16_t>(k.x + 32768),
                                static_cast<uint16_t>(k.y + 32768),
                                static_cast<uint16_t>(k.z + 32768));
    tree->setNodeValue(ok, v > occ ? 3.5f : -2.0f, true);
  });
  tree->updateInnerOccupancy();
  return std::make_shared<fcl::OcTreed>(tree);
}

std::shared_ptr<fcl::CollisionGeometryd> fclBodyOf(const RobotModel& rm, fcl::Transform3d* tf,
                                                   const RobotPose& p) {
  const OracleBody o = oracleBody(rm, p);
  tf->setIdentity();
  tf->linear() = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  if (o.shape == BodyShape::kSphere) {
    tf->translation() = Eigen::Vector3d(o.cx, o.cy, o.cz);
    return std::make_shared<fcl::Sphered>(o.r);
  }
  tf->translation() = Eigen::Vector3d(o.cx, o.cy, 0.5 * (o.z_lo + o.z_hi));
  if (o.shape == BodyShape::kCylinder)
    return std::make_shared<fcl::Cylinderd>(o.r, o.z_hi - o.z_lo);
  return std::make_shared<fcl::Boxd>(2 * o.hx, 2 * o.hy, o.z_hi - o.z_lo);
}

}  // namespace

TEST_CASE("collision: optimistic mode agrees with FCL's own fcl::OcTree", "[collision][fcl]") {
  const RandomWorld w = worldA();
  const double res = w.map.resolution();
  const auto octree = fclOctreeOf(w.map);
  fcl::CollisionObjectd tree_obj(octree);
  uint64_t seed = 400;
  for (const auto& r : testRobots()) {
    std::mt19937_64 g(++seed);
    CollisionConfig opt;
    opt.unknown_is_obstacle = false;
    const CollisionChecker checker(w.map, r.robot, opt);
    const ObstacleRule rule{w.map, false, nullptr};
    int poses = 0, colliding = 0, disagree = 0, ties = 0;
    for (int i = 0; i < 600; ++i) {
      const RobotPose p = randomPose(g, w, r.robot, i % 2 == 1);
      fcl::Transform3d tf;
      fcl::CollisionObjectd body(fclBodyOf(r.robot, &tf, p), tf);
      fcl::CollisionRequestd req;
      fcl::CollisionResultd res_fcl;
      fcl::collide(&tree_obj, &body, req, res_fcl);
      const bool fcl_hit = res_fcl.isCollision();
      const bool ours = !checker.isValid(p);
      const OracleBody o = oracleBody(r.robot, p);
      VoxelKey lo, hi;
      oracleKeyBox(o, res, &lo, &hi);
      const auto obstacles = obstaclesIn(rule, lo, hi);
      const bool tie =
          oracleCollides(o, obstacles, res, +kTie) != oracleCollides(o, obstacles, res, -kTie);
      ++poses;
      colliding += fcl_hit;
      if (tie) {
        ++ties;
      } else if (fcl_hit != ours) {
        ++disagree;
      }
    }
    WARN(r.name << " vs fcl::OcTree: " << poses << " poses, " << colliding
                << " colliding in FCL, disagreements " << disagree << ", ties " << ties);
    REQUIRE(disagree == 0);
    REQUIRE(colliding > poses / 10);
  }
}

TEST_CASE("collision: many threads query one checker", "[collision][threads]") {
  const RandomWorld w = worldA();
  const RobotModel rm = testRobots()[1].robot;  // ground box
  FreeVolume fv(w.map.resolution());
  fv.addBody(rm, RobotPose(0.1, 0.1, 0.0, 0.0));
  const CollisionChecker checker(w.map, rm, {}, &fv);
  std::mt19937_64 g(500);
  std::vector<RobotPose> poses;
  for (int i = 0; i < 400; ++i) poses.push_back(randomPose(g, w, rm, i % 2 == 1));
  std::vector<char> serial;
  for (const auto& p : poses) serial.push_back(checker.isValid(p));
  std::atomic<int> mismatches{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t i = 0; i < poses.size(); ++i) {
        const size_t j = (i * 7 + t * 13) % poses.size();
        if (checker.isValid(poses[j]) != static_cast<bool>(serial[j])) ++mismatches;
        if (j + 1 < poses.size()) (void)checker.isMotionValid(poses[j], poses[j + 1]);
      }
    });
  }
  for (auto& th : threads) th.join();
  REQUIRE(mismatches == 0);
}

TEST_CASE("collision: bad input is named", "[collision][errors]") {
  const OccupancyMap map;
  CollisionConfig bad;
  bad.motion_step_fraction = 0.0;
  REQUIRE_THROWS_AS(CollisionChecker(map, RobotModel::ground(), bad), csqmi::InvalidArgument);
  try {
    bad.validate();
  } catch (const csqmi::InvalidArgument& e) {
    CHECK(std::string(e.what()).find("motion_step_fraction") != std::string::npos);
  }
  const FreeVolume fv(0.05);
  REQUIRE_THROWS_AS(CollisionChecker(map, RobotModel::ground(), {}, &fv), csqmi::InvalidArgument);
  REQUIRE_THROWS_AS(FreeVolume(0.0), csqmi::InvalidArgument);
  RobotModel sphere_ground = RobotModel::ground();
  sphere_ground.body.shape = BodyShape::kSphere;
  REQUIRE_THROWS_AS(CollisionChecker(map, sphere_ground), csqmi::InvalidArgument);
  const CollisionChecker checker(map, RobotModel::ground());
  const RobotPose nan_pose(std::nan(""), 0, 0, 0);
  CHECK_FALSE(checker.isValid(nan_pose));
  CHECK_FALSE(checker.isMotionValid(RobotPose(), nan_pose));
  REQUIRE_THROWS_AS(checker.check(nan_pose), csqmi::InvalidArgument);
  FreeVolume fv2(0.1);
  REQUIRE_THROWS_AS(fv2.addCell(VoxelKey(csqmi::mapping::kKeyLimit, 0, 0)), csqmi::OutOfRange);
  // A body reaching beyond the key range is in unknown space: invalid by default.
  CHECK_FALSE(checker.isValid(RobotPose(1.0e6, 0, 0, 0)));
}

#ifdef CSQMI_TEST_HAVE_IO
TEST_CASE("collision: geb079.bt poses agree with the brute-force oracle", "[collision][real]") {
  const OccupancyMap map = csqmi::io::importBt(std::string(CSQMI_DATA_DIR) + "/worlds/geb079.bt");
  VoxelKey kmin, kmax;
  REQUIRE(map.knownBounds(&kmin, &kmax));
  const double res = map.resolution();
  // The floor's top is at z = 0 (occupied cells [-0.08, 0), free above): the ground robot's base.
  std::mt19937_64 g(600);
  for (const auto& r : {testRobots()[0], testRobots()[1], testRobots()[2]}) {
    for (const bool unknown_is_obstacle : {true, false}) {
      CollisionConfig cfg;
      cfg.unknown_is_obstacle = unknown_is_obstacle;
      const CollisionChecker checker(map, r.robot, cfg);
      const ObstacleRule rule{map, unknown_is_obstacle, nullptr};
      int colliding = 0, missed = 0, false_alarms = 0;
      const int n = 300;
      for (int i = 0; i < n; ++i) {
        const double z = r.robot.kind == RobotKind::kGround ? 0.0 : uniform(g, 0.5, 2.2);
        const RobotPose p(uniform(g, kmin.x * res, (kmax.x + 1) * res),
                          uniform(g, kmin.y * res, (kmax.y + 1) * res), z, uniform(g, -kPi, kPi));
        const OracleBody o = oracleBody(r.robot, p);
        VoxelKey lo, hi;
        oracleKeyBox(o, res, &lo, &hi);
        const auto obstacles = obstaclesIn(rule, lo, hi);
        const bool got = !checker.isValid(p);
        colliding += got;
        if (oracleCollides(o, obstacles, res, -kTie) && !got) ++missed;
        if (!oracleCollides(o, obstacles, res, kTouch) && got) ++false_alarms;
      }
      WARN(r.name << " on geb079" << (unknown_is_obstacle ? ", unknown = obstacle" : ", optimistic")
                  << ": " << n << " poses, " << colliding << " colliding, missed " << missed
                  << ", false alarms " << false_alarms);
      REQUIRE(missed == 0);
      REQUIRE(false_alarms == 0);
      REQUIRE(colliding > 0);
      REQUIRE(colliding < n);
    }
  }
}
#endif
