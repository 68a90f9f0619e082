#pragma once
/// @file Analytic worlds for the roadmap's tests (tests/planning/test_roadmap.cpp) and benchmark
/// (bench/planning/bench_roadmap.cpp): free space is a box minus axis-aligned boxes and vertical
/// pillars, with closed-form collision tests of robot.hpp's bodies (the oracle the roadmap is
/// checked against); the rooms, maze, pillar and aerial worlds; goal sampling.
#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <random>
#include <utility>
#include <vector>

#include "csqmi/core/pose.hpp"
#include "csqmi/planning/roadmap.hpp"
#include "csqmi/planning/robot.hpp"
#include "test_support.hpp"

namespace csqmi::test::analytic {

using csqmi::RobotPose;
using csqmi::planning::BodyShape;
using csqmi::planning::RoadmapConfig;
using csqmi::planning::RobotKind;
using csqmi::planning::RobotModel;
using csqmi::planning::ValidityOracle;
using Box = Eigen::AlignedBox3d;
using Vec3 = Eigen::Vector3d;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;

/// A vertical cylinder obstacle.
struct Pillar {
  double x, y, r, z0, z1;
};

/// Analytic world: free space is `space` minus axis-aligned boxes and vertical pillars; the robot
/// body is robot.hpp's (ground: footprint over a slab above the floor; aerial: sphere, vertical
/// cylinder or yawed box centred on the base). Collision tests are closed form.
///
/// isMotionValid follows ValidityOracle's contract (ground: turn in place at a to face b, then
/// drive; aerial: straight line with the yaw interpolated from a's to b's) and samples every 1 cm
/// and 1 deg, finer than the contract's half voxel. For timing, every call is charged "isValid
/// equivalents" (one per isValid; one per 5 cm or 5 deg of a motion, i.e. a checker at half-voxel
/// steps of a 0.1 m map), optionally busy-waiting cost_us per equivalent.
class AnalyticWorld final : public ValidityOracle {
 public:
  AnalyticWorld(RobotModel robot, Box space) : robot_(std::move(robot)), space_(space) {}
  AnalyticWorld(const AnalyticWorld& o)
      : cost_us(o.cost_us),
        robot_(o.robot_),
        space_(o.space_),
        boxes_(o.boxes_),
        pillars_(o.pillars_) {}

  void addBox(const Vec3& lo, const Vec3& hi) { boxes_.emplace_back(lo, hi); }
  void addPillar(const Pillar& p) { pillars_.push_back(p); }
  [[nodiscard]] const Box& space() const { return space_; }
  [[nodiscard]] const RobotModel& robot() const { return robot_; }

  /// Exact test of the body at p, its inflation reduced by shrink_m on every side.
  [[nodiscard]] bool collides(const RobotPose& p, double shrink_m = 0.0) const {
    return collidesWith(p, shrink_m, boxes_, pillars_);
  }

  bool isValid(const RobotPose& p) const override {
    ++valid_calls;
    charge(1.0);
    return !collides(p);
  }

  bool isMotionValid(const RobotPose& a, const RobotPose& b) const override {
    ++motion_calls;
    // Obstacles near the motion only (a broadphase, so the dense sampling stays cheap).
    const double r = bodyRadius() + 0.01;
    const Box swept(a.position().cwiseMin(b.position()) - Vec3::Constant(r + 1.0),
                    a.position().cwiseMax(b.position()) + Vec3::Constant(r + 1.0));
    std::vector<Box> near_boxes;
    for (const Box& o : boxes_) {
      if (o.intersects(swept)) near_boxes.push_back(o);
    }
    std::vector<Pillar> near_pillars;
    for (const Pillar& o : pillars_) {
      if (Box(Vec3(o.x - o.r, o.y - o.r, o.z0), Vec3(o.x + o.r, o.y + o.r, o.z1))
              .intersects(swept)) {
        near_pillars.push_back(o);
      }
    }
    double equiv = 0.0;
    auto free = [&](const RobotPose& p, double weight) {
      equiv += weight;
      return !collidesWith(p, 0.0, near_boxes, near_pillars);
    };
    bool ok = true;
    const bool invariant = robot_.body.shape != BodyShape::kBox;
    constexpr double kStep = 0.01, kYawStep = 1.0 * kDeg, kW = 0.2;
    if (robot_.kind == RobotKind::kGround) {
      const double d = std::hypot(b.x - a.x, b.y - a.y);
      const double h = d > 1e-9 ? std::atan2(b.y - a.y, b.x - a.x) : b.yaw_rad;
      ok = free(a, kW);
      if (ok && !invariant) {
        const double dy = csqmi::angleDiff(a.yaw_rad, h);
        const int n = static_cast<int>(std::ceil(std::abs(dy) / kYawStep));
        for (int i = 1; ok && i <= n; ++i) {
          RobotPose p = a;
          p.yaw_rad = a.yaw_rad + dy * i / n;
          ok = free(p, kW);
        }
      }
      if (d > 1e-9) {
        const int n = std::max(1, static_cast<int>(std::ceil(d / kStep)));
        for (int i = 1; ok && i <= n; ++i) {
          const double f = static_cast<double>(i) / n;
          ok = free(RobotPose(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), a.z, h), kW);
        }
      }
    } else {
      const double len = (b.position() - a.position()).norm();
      const double dy = csqmi::angleDiff(a.yaw_rad, b.yaw_rad);
      int n = std::max(1, static_cast<int>(std::ceil(len / kStep)));
      if (!invariant) n = std::max(n, static_cast<int>(std::ceil(std::abs(dy) / kYawStep)));
      for (int i = 0; ok && i <= n; ++i) {
        const double f = static_cast<double>(i) / n;
        const Vec3 p = a.position() + f * (b.position() - a.position());
        ok = free(RobotPose(p.x(), p.y(), p.z(), a.yaw_rad + f * dy), kW);
      }
    }
    charge(equiv);
    return ok;
  }

  /// Horizontal bounding radius of the (uninflated + margin) body.
  [[nodiscard]] double bodyRadius() const {
    const auto& b = robot_.body;
    if (b.shape == BodyShape::kBox) {
      return std::hypot(0.5 * b.length_m + b.margin_m, 0.5 * b.width_m + b.margin_m);
    }
    return b.radius_m + b.margin_m;
  }

  void resetCounters() const {
    valid_calls = 0;
    motion_calls = 0;
    equivalent_milli = 0;
  }
  [[nodiscard]] double equivalents() const { return equivalent_milli.load() / 1000.0; }

  double cost_us = 0.0;  ///< Busy-wait per isValid equivalent (timing only).
  mutable std::atomic<uint64_t> valid_calls{0};
  mutable std::atomic<uint64_t> motion_calls{0};
  mutable std::atomic<uint64_t> equivalent_milli{0};

 private:
  void charge(double equiv) const {
    equivalent_milli += static_cast<uint64_t>(std::llround(equiv * 1000.0));
    if (cost_us > 0.0) {
      const auto until = std::chrono::steady_clock::now() +
                         std::chrono::nanoseconds(static_cast<int64_t>(cost_us * equiv * 1e3));
      while (std::chrono::steady_clock::now() < until) {
      }
    }
  }

  // 2D footprint: a circle of radius r, or a rectangle of half extents hx, hy rotated by yaw.
  struct Footprint {
    bool circle;
    double cx, cy, r, hx, hy, c, s;
  };

  static bool circleHitsRect(double cx, double cy, double r, double x0, double y0, double x1,
                             double y1) {
    const double dx = std::max({x0 - cx, 0.0, cx - x1});
    const double dy = std::max({y0 - cy, 0.0, cy - y1});
    return dx * dx + dy * dy < r * r;
  }

  static bool footprintHitsRect(const Footprint& f, double x0, double y0, double x1, double y1) {
    if (f.circle) return circleHitsRect(f.cx, f.cy, f.r, x0, y0, x1, y1);
    // Separating axis test: world x, world y, the footprint's two axes.
    const double ex = 0.5 * (x1 - x0), ey = 0.5 * (y1 - y0);
    const double dx = 0.5 * (x0 + x1) - f.cx, dy = 0.5 * (y0 + y1) - f.cy;
    const double ac = std::abs(f.c), as = std::abs(f.s);
    if (std::abs(dx) >= ex + ac * f.hx + as * f.hy) return false;
    if (std::abs(dy) >= ey + as * f.hx + ac * f.hy) return false;
    const double du = dx * f.c + dy * f.s, dv = -dx * f.s + dy * f.c;
    if (std::abs(du) >= f.hx + ac * ex + as * ey) return false;
    if (std::abs(dv) >= f.hy + as * ex + ac * ey) return false;
    return true;
  }

  static bool footprintHitsCircle(const Footprint& f, double px, double py, double pr) {
    if (f.circle) return std::hypot(px - f.cx, py - f.cy) < f.r + pr;
    const double dx = px - f.cx, dy = py - f.cy;
    const double u = dx * f.c + dy * f.s, v = -dx * f.s + dy * f.c;
    return circleHitsRect(u, v, pr, -f.hx, -f.hy, f.hx, f.hy);
  }

  bool collidesWith(const RobotPose& p, double shrink, const std::vector<Box>& boxes,
                    const std::vector<Pillar>& pillars) const {
    const auto& b = robot_.body;
    const double m = b.margin_m - shrink;
    if (robot_.kind == RobotKind::kAerial && b.shape == BodyShape::kSphere) {
      const double R = b.radius_m + m;
      const Vec3 c = p.position();
      if ((c.array() - R < space_.min().array()).any() ||
          (c.array() + R > space_.max().array()).any()) {
        return true;
      }
      for (const Box& o : boxes) {
        const Vec3 q = c.cwiseMax(o.min()).cwiseMin(o.max());
        if ((q - c).squaredNorm() < R * R) return true;
      }
      for (const Pillar& o : pillars) {
        const double dz = std::max({o.z0 - c.z(), 0.0, c.z() - o.z1});
        const double dh = std::max(std::hypot(c.x() - o.x, c.y() - o.y) - o.r, 0.0);
        if (dh * dh + dz * dz < R * R) return true;
      }
      return false;
    }
    Footprint f{};
    f.cx = p.x;
    f.cy = p.y;
    f.c = std::cos(p.yaw_rad);
    f.s = std::sin(p.yaw_rad);
    double hx_aabb, hy_aabb;
    if (b.shape == BodyShape::kBox) {
      f.circle = false;
      f.hx = 0.5 * b.length_m + m;
      f.hy = 0.5 * b.width_m + m;
      hx_aabb = std::abs(f.c) * f.hx + std::abs(f.s) * f.hy;
      hy_aabb = std::abs(f.s) * f.hx + std::abs(f.c) * f.hy;
    } else {
      f.circle = true;
      f.r = b.radius_m + m;
      hx_aabb = hy_aabb = f.r;
    }
    double z0, z1;
    if (robot_.kind == RobotKind::kGround) {
      z0 = p.z + b.clearance_m - m;
      z1 = p.z + b.height_m + m;
    } else {
      z0 = p.z - 0.5 * b.height_m - m;
      z1 = p.z + 0.5 * b.height_m + m;
    }
    if (p.x - hx_aabb < space_.min().x() || p.x + hx_aabb > space_.max().x() ||
        p.y - hy_aabb < space_.min().y() || p.y + hy_aabb > space_.max().y() ||
        z0 < space_.min().z() || z1 > space_.max().z()) {
      return true;
    }
    for (const Box& o : boxes) {
      if (z1 <= o.min().z() || z0 >= o.max().z()) continue;
      if (footprintHitsRect(f, o.min().x(), o.min().y(), o.max().x(), o.max().y())) return true;
    }
    for (const Pillar& o : pillars) {
      if (z1 <= o.z0 || z0 >= o.z1) continue;
      if (footprintHitsCircle(f, o.x, o.y, o.r)) return true;
    }
    return false;
  }

  RobotModel robot_;
  Box space_;
  std::vector<Box> boxes_;
  std::vector<Pillar> pillars_;
};

// ---------------------------------------------------------------------------------------------
// Worlds.

inline RobotModel groundCylinder() { return RobotModel::ground(0.5); }  // r 0.22 + 0.05 m margin

inline RobotModel groundBox() {
  RobotModel r = RobotModel::ground(0.5);
  r.body.shape = BodyShape::kBox;
  r.body.length_m = 0.5;
  r.body.width_m = 0.36;
  return r;
}

inline RobotModel aerialSphere() { return RobotModel::aerial(); }  // r 0.25 + 0.05 m, z 0.5 - 2.5

inline RobotModel aerialBox() {
  RobotModel r = RobotModel::aerial();
  r.body.shape = BodyShape::kBox;
  r.body.length_m = 0.7;
  r.body.width_m = 0.3;
  r.body.height_m = 0.3;
  return r;
}

/// Three rooms joined by 1 m doors, a sealed closet (valid but unreachable inside), furniture,
/// an overhang above the robot's top and two pillars. 16 x 12 m.
inline AnalyticWorld roomsWorld(const RobotModel& robot) {
  AnalyticWorld w(robot, Box(Vec3(0, 0, 0), Vec3(16, 12, 2.5)));
  const double h = 2.0;
  // Wall A (x 5.3 - 5.5), doors at y 2 - 3 and 8.5 - 9.5.
  w.addBox({5.3, 0, 0}, {5.5, 2.0, h});
  w.addBox({5.3, 3.0, 0}, {5.5, 8.5, h});
  w.addBox({5.3, 9.5, 0}, {5.5, 12, h});
  // Wall B (x 10.6 - 10.8), door at y 5 - 6.
  w.addBox({10.6, 0, 0}, {10.8, 5.0, h});
  w.addBox({10.6, 6.0, 0}, {10.8, 12, h});
  // Wall C splitting the left room (y 6 - 6.2), door at x 1 - 2.
  w.addBox({0, 6.0, 0}, {1.0, 6.2, h});
  w.addBox({2.0, 6.0, 0}, {5.3, 6.2, h});
  // Sealed closet x 12.5 - 15, y 8.5 - 11.
  w.addBox({12.5, 8.5, 0}, {15.0, 8.7, h});
  w.addBox({12.5, 10.8, 0}, {15.0, 11.0, h});
  w.addBox({12.5, 8.7, 0}, {12.7, 10.8, h});
  w.addBox({14.8, 8.7, 0}, {15.0, 10.8, h});
  // Furniture and an overhang at 0.8 - 1.0 m (above the body's top at 0.65 m: no collision).
  w.addBox({7.0, 4.0, 0}, {8.5, 5.0, 0.75});
  w.addBox({2.5, 1.5, 0}, {3.5, 2.0, 1.8});
  w.addBox({12.0, 2.0, 0}, {13.0, 3.5, 0.9});
  w.addBox({13.5, 5.0, 0.8}, {15.0, 7.0, 1.0});
  w.addPillar({8.0, 8.0, 0.3, 0, h});
  w.addPillar({3.0, 9.0, 0.25, 0, h});
  return w;
}

/// A perfect maze of 8 x 8 cells (1.5 m pitch, 0.2 m walls, 1.3 m corridors) from a fixed seed,
/// with a few extra openings so that routes have alternatives.
inline AnalyticWorld mazeWorld(const RobotModel& robot, uint64_t seed) {
  constexpr int N = 8;
  constexpr double P = 1.5, t = 0.2, h = 2.0;
  AnalyticWorld w(robot, Box(Vec3(0, 0, 0), Vec3(N * P + t, N * P + t, 2.5)));
  // walls: east[i][j] between (i,j) and (i+1,j); north[i][j] between (i,j) and (i,j+1).
  bool east[N][N], north[N][N], seen[N][N] = {};
  for (auto& r : east) std::fill(std::begin(r), std::end(r), true);
  for (auto& r : north) std::fill(std::begin(r), std::end(r), true);
  std::mt19937_64 g(seed);
  std::vector<std::pair<int, int>> stack{{0, 0}};
  seen[0][0] = true;
  while (!stack.empty()) {
    auto [i, j] = stack.back();
    std::vector<int> dirs;
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int d = 0; d < 4; ++d) {
      const int a = i + di[d], b = j + dj[d];
      if (a >= 0 && b >= 0 && a < N && b < N && !seen[a][b]) dirs.push_back(d);
    }
    if (dirs.empty()) {
      stack.pop_back();
      continue;
    }
    const int d = dirs[g() % dirs.size()];
    const int a = i + di[d], b = j + dj[d];
    if (d == 0) east[i][j] = false;
    if (d == 1) east[a][b] = false;
    if (d == 2) north[i][j] = false;
    if (d == 3) north[a][b] = false;
    seen[a][b] = true;
    stack.emplace_back(a, b);
  }
  for (int k = 0; k < 6; ++k) east[g() % (N - 1)][g() % N] = false;
  for (int k = 0; k < 6; ++k) north[g() % N][g() % (N - 1)] = false;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      if (i + 1 < N && east[i][j])
        w.addBox({(i + 1) * P, j * P, 0}, {(i + 1) * P + t, (j + 1) * P + t, h});
      if (j + 1 < N && north[i][j])
        w.addBox({i * P, (j + 1) * P, 0}, {(i + 1) * P + t, (j + 1) * P + t, h});
    }
  }
  // Outer walls.
  w.addBox({0, 0, 0}, {N * P + t, t, h});
  w.addBox({0, N * P, 0}, {N * P + t, N * P + t, h});
  w.addBox({0, 0, 0}, {t, N * P + t, h});
  w.addBox({N * P, 0, 0}, {N * P + t, N * P + t, h});
  return w;
}

/// Round and square pillars, surface gaps >= 0.9 m (no passage is marginal for a 0.54 m body at a
/// 0.1 m grid). 14 x 10 m.
inline AnalyticWorld pillarWorld(const RobotModel& robot, uint64_t seed) {
  AnalyticWorld w(robot, Box(Vec3(0, 0, 0), Vec3(14, 10, 2.5)));
  std::mt19937_64 g(seed);
  struct C {
    double x, y, r;
  };
  std::vector<C> placed{{1.0, 1.0, 0.0}};  // keep the start free
  for (int attempt = 0; attempt < 4000 && placed.size() < 40; ++attempt) {
    const double r = csqmi::test::uniform(g, 0.15, 0.45);
    const double x = csqmi::test::uniform(g, 1.5, 12.5), y = csqmi::test::uniform(g, 1.5, 8.5);
    bool ok = x - r > 1.0 && y - r > 1.0 && x + r < 13.0 && y + r < 9.0;
    for (const C& c : placed) ok = ok && std::hypot(c.x - x, c.y - y) >= c.r + r + 0.9;
    if (!ok) continue;
    placed.push_back({x, y, r});
    if (placed.size() % 3 == 0) {
      const double s = r / std::sqrt(2.0);  // a square inscribed in the keep-out circle
      w.addBox({x - s, y - s, 0}, {x + s, y + s, 2.0});
    } else {
      w.addPillar({x, y, r, 0, 2.0});
    }
  }
  return w;
}

/// Aerial: a low ceiling over x < 4 (base z <= 1.3 there), a wall across the whole width at
/// x 6 - 6.3 up to 1.5 m (fly over: base z >= 1.8), floor-to-ceiling pillars, and a sealed box
/// (valid but unreachable inside). 12 x 10 x 3 m.
inline AnalyticWorld aerialWorld(const RobotModel& robot) {
  AnalyticWorld w(robot, Box(Vec3(0, 0, 0), Vec3(12, 10, 3.0)));
  w.addBox({0, 0, 1.6}, {4.0, 10, 3.0});
  w.addBox({6.0, 0, 0}, {6.3, 10, 1.5});
  w.addPillar({2.5, 5.0, 0.3, 0, 3});
  w.addPillar({8.5, 3.0, 0.4, 0, 3});
  w.addPillar({9.0, 6.0, 0.3, 0, 3});
  // Sealed box x 9 - 11.5, y 7 - 9.5, z 0 - 2.2 (interior z 0 - 2.0).
  w.addBox({9.0, 7.0, 0}, {11.5, 7.2, 2.2});
  w.addBox({9.0, 9.3, 0}, {11.5, 9.5, 2.2});
  w.addBox({9.0, 7.2, 0}, {9.2, 9.3, 2.2});
  w.addBox({11.3, 7.2, 0}, {11.5, 9.3, 2.2});
  w.addBox({9.0, 7.0, 2.0}, {11.5, 9.5, 2.2});
  return w;
}

inline RoadmapConfig configFor(const AnalyticWorld& w, uint64_t seed = 1) {
  RoadmapConfig c;
  c.bounds = w.space();
  c.seed = seed;
  if (w.robot().kind == RobotKind::kGround) c.ground_z_m = 0.0;
  return c;
}

/// Random valid goal poses (uniform position and yaw), `inside` restricting where they are drawn.
inline std::vector<RobotPose> sampleGoals(const AnalyticWorld& w, size_t n, uint64_t seed,
                                          const Box& inside) {
  std::mt19937_64 g(seed);
  std::vector<RobotPose> out;
  const bool ground = w.robot().kind == RobotKind::kGround;
  const double z0 = ground ? 0.0 : std::max(inside.min().z(), w.robot().min_altitude_m);
  const double z1 = ground ? 0.0 : std::min(inside.max().z(), w.robot().max_altitude_m);
  for (int attempt = 0; out.size() < n && attempt < 100000; ++attempt) {
    RobotPose p(csqmi::test::uniform(g, inside.min().x(), inside.max().x()),
                csqmi::test::uniform(g, inside.min().y(), inside.max().y()),
                ground ? 0.0 : csqmi::test::uniform(g, z0, z1), csqmi::test::uniform(g, -kPi, kPi));
    if (!w.collides(p)) out.push_back(p);
  }
  return out;
}

}  // namespace csqmi::test::analytic
