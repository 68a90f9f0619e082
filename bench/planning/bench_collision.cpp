/// @file bench_collision: csqmi::planning::CollisionChecker against FCL's own fcl::OcTree over a
/// liboctomap copy of the same map, in the same process, on the same random poses.
///
///   bench_collision [--poses N] [--motions N] [--seed S] [--cpu-time] [--map FILE.bt]
///
/// Maps: data/worlds/geb079.bt (a partly observed building: most walls are unknown cells) and a
/// synthetic 20 x 20 x 3 m office at 0.1 m built here (walls, doors, furniture, an unexplored
/// wing). Robots: ground cylinder and ground box on the floor (z = 0 in both maps), aerial sphere
/// at 0.5 - 2.5 m. Poses are uniform over the map's known bounds (ground: on the floor), yaw
/// uniform. Per pose, the three methods are timed one after the other (interleaved, so machine
/// load hits all alike; the order rotates from pose to pose, so each method runs first, on cold
/// caches, for a third of the poses), each call on its own:
///  - csqmi, unknown = obstacle (the default);
///  - csqmi optimistic (unknown = free, FCL's semantics);
///  - fcl::OcTree: fcl::collide(octree object, body object) with FCL's default request, the body
///    object's transform and AABB updated per pose (the usual FCL usage), unknown = free.
/// "agree" counts poses where csqmi optimistic and FCL give the same answer.
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "csqmi/io/map_export.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/planning/collision.hpp"

namespace {
using csqmi::bench::quantile;

using csqmi::RobotPose;
using csqmi::mapping::MapConfig;
using csqmi::mapping::OccupancyMap;
using csqmi::mapping::VoxelKey;
using csqmi::planning::BodyShape;
using csqmi::planning::CollisionChecker;
using csqmi::planning::CollisionConfig;
using csqmi::planning::RobotKind;
using csqmi::planning::RobotModel;

constexpr double kPi = 3.14159265358979323846;

/// Wall clock by default; with --cpu-time the thread's CPU clock (leaves out waiting for a core on
/// a loaded machine).
struct Clock {
  static inline bool cpu_time = false;
  static int64_t now() {
    if (cpu_time) {
      timespec ts;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
    }
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

/// The synthetic office: 20 x 20 x 3 m at 0.1 m, floor below z = 0 and ceiling above 2.9 m
/// occupied; outer walls, a 4 x 4 grid of rooms with 1 m doors, desks and shelves (their insides
/// unknown, as a sensor never sees them); the wing x > 15 m is unexplored (unknown).
OccupancyMap syntheticOffice() {
  MapConfig cfg;
  cfg.resolution_m = 0.1;
  OccupancyMap map(cfg);
  const float free_lo = map.logOddsParams().min, occ_lo = map.logOddsParams().max;
  const int nx = 200, ny = 200, nz = 30;
  std::vector<uint8_t> st(static_cast<size_t>(nx) * ny * (nz + 1), 0);  // 0 free 1 occ 2 unknown
  auto at = [&](int x, int y, int z) -> uint8_t& {
    return st[(static_cast<size_t>(z + 1) * ny + y) * nx + x];
  };
  auto fill = [&](int x0, int x1, int y0, int y1, int z0, int z1, uint8_t v) {
    for (int z = std::max(z0, -1); z < std::min(z1, nz); ++z)
      for (int y = std::max(y0, 0); y < std::min(y1, ny); ++y)
        for (int x = std::max(x0, 0); x < std::min(x1, nx); ++x) at(x, y, z) = v;
  };
  fill(0, nx, 0, ny, -1, 0, 1);   // floor
  fill(0, nx, 0, ny, 29, 30, 1);  // ceiling
  fill(0, 2, 0, ny, 0, 29, 1);    // outer walls
  fill(nx - 2, nx, 0, ny, 0, 29, 1);
  fill(0, nx, 0, 2, 0, 29, 1);
  fill(0, nx, ny - 2, ny, 0, 29, 1);
  for (int w = 50; w < 200; w += 50) {  // interior walls every 5 m, a 1 m door in each room side
    fill(w - 1, w + 1, 0, ny, 0, 29, 1);
    fill(0, nx, w - 1, w + 1, 0, 29, 1);
    for (int d = 20; d < 200; d += 50) {
      fill(w - 1, w + 1, d, d + 10, 0, 21, 0);
      fill(d, d + 10, w - 1, w + 1, 0, 21, 0);
    }
  }
  std::mt19937_64 g(7);
  std::uniform_int_distribution<int> ux(5, nx - 20), uy(5, ny - 20);
  for (int i = 0; i < 120; ++i) {  // desks 1.2 x 0.6 x 0.75 m: a top on legs
    const int x = ux(g), y = uy(g);
    fill(x, x + 12, y, y + 6, 7, 8, 1);
    fill(x, x + 1, y, y + 1, 0, 7, 1);
    fill(x + 11, x + 12, y + 5, y + 6, 0, 7, 1);
  }
  for (int i = 0; i < 60; ++i) {  // shelves 0.4 x 1.0 x 1.8 m, inside unknown
    const int x = ux(g), y = uy(g);
    fill(x, x + 4, y, y + 10, 0, 18, 1);
    fill(x + 1, x + 3, y + 1, y + 9, 1, 17, 2);
  }
  fill(150, nx, 0, ny, -1, nz, 2);  // the unexplored wing
  for (int z = -1; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const uint8_t v = at(x, y, z);
        if (v == 2) continue;
        map.setLogOdds(VoxelKey(x, y, z), v == 1 ? occ_lo : free_lo);
      }
  return map;
}

/// FCL's octree over a liboctomap copy of the known cells (occupied at clamp max, free at clamp
/// min; unknown cells absent: FCL treats them as free).
std::shared_ptr<fcl::OcTreed> fclOctreeOf(const OccupancyMap& map, double* build_s) {
  const int64_t t0 = Clock::now();
  auto tree = std::make_shared<octomap::OcTree>(map.resolution());
  const float occ = map.logOddsParams().occupied;
  map.forEachKnown([&](const VoxelKey& k, float v) {
    const octomap::OcTreeKey ok(static_cast<uint16_t>(k.x + 32768),
                                static_cast<uint16_t>(k.y + 32768),
                                static_cast<uint16_t>(k.z + 32768));
    tree->setNodeValue(ok, v > occ ? 3.5f : -2.0f, true);
  });
  tree->updateInnerOccupancy();  // fcl::OcTree prunes by inner occupancy
  auto fcl_tree = std::make_shared<fcl::OcTreed>(tree);
  *build_s = static_cast<double>(Clock::now() - t0) * 1e-9;
  return fcl_tree;
}

/// The same inflated body as an FCL shape and its transform at a pose (robot.hpp placement).
std::shared_ptr<fcl::CollisionGeometryd> fclBody(const RobotModel& rm) {
  const auto& b = rm.body;
  const double m = b.margin_m;
  const double h =
      rm.kind == RobotKind::kGround ? b.height_m - b.clearance_m + 2 * m : b.height_m + 2 * m;
  switch (b.shape) {
    case BodyShape::kSphere:
      return std::make_shared<fcl::Sphered>(b.radius_m + m);
    case BodyShape::kCylinder:
      return std::make_shared<fcl::Cylinderd>(b.radius_m + m, h);
    case BodyShape::kBox:
      return std::make_shared<fcl::Boxd>(b.length_m + 2 * m, b.width_m + 2 * m, h);
  }
  return nullptr;
}
fcl::Transform3d fclTransform(const RobotModel& rm, const RobotPose& p) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double z = p.z;
  if (rm.kind == RobotKind::kGround) z += 0.5 * (rm.body.clearance_m + rm.body.height_m);
  tf.translation() = Eigen::Vector3d(p.x, p.y, z);
  return tf;
}

struct NamedRobot {
  const char* name;
  RobotModel robot;
};

std::vector<NamedRobot> robots() {
  std::vector<NamedRobot> out;
  out.push_back({"ground cylinder r0.22+0.05", RobotModel::ground(0.5)});
  RobotModel box = RobotModel::ground(0.5);
  box.body.shape = BodyShape::kBox;  // the 0.6 x 0.4 x 0.4 m box robot, 0.1 m clearance
  box.body.length_m = 0.6;
  box.body.width_m = 0.4;
  box.body.clearance_m = 0.1;
  box.body.height_m = 0.5;
  box.body.margin_m = 0.05;
  out.push_back({"ground box 0.6x0.4+0.05", box});
  out.push_back({"aerial sphere r0.25+0.05", RobotModel::aerial()});
  return out;
}

struct Row {
  std::string map, robot;
  double collide_def, collide_opt, collide_fcl;
  double med_def, p90_def, med_opt, p90_opt, med_fcl, p90_fcl;
  double free_def, free_opt, free_fcl;  // medians over the poses each method found free
  int agree, poses;
  double motion_med, motion_p90, motion_valid;
};

Row runOne(const std::string& map_name, const OccupancyMap& map, const fcl::CollisionObjectd& tree,
           const NamedRobot& nr, int poses, int motions, uint64_t seed) {
  const RobotModel& rm = nr.robot;
  VoxelKey kmin, kmax;
  (void)map.knownBounds(&kmin, &kmax);
  const double res = map.resolution();
  const double x0 = kmin.x * res, x1 = (kmax.x + 1) * res, y0 = kmin.y * res,
               y1 = (kmax.y + 1) * res;
  const double z0 = std::max(rm.min_altitude_m, kmin.z * res),
               z1 = std::min(rm.max_altitude_m, (kmax.z + 1) * res);
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<RobotPose> ps;
  for (int i = 0; i < poses; ++i) {
    const double z = rm.kind == RobotKind::kGround ? 0.0 : z0 + U(g) * (z1 - z0);
    ps.emplace_back(x0 + U(g) * (x1 - x0), y0 + U(g) * (y1 - y0), z, -kPi + 2 * kPi * U(g));
  }
  CollisionConfig opt;
  opt.unknown_is_obstacle = false;
  const CollisionChecker def_checker(map, rm), opt_checker(map, rm, opt);
  fcl::CollisionObjectd body(fclBody(rm));
  std::vector<double> t_def, t_opt, t_fcl, f_def, f_opt, f_fcl;
  int c_def = 0, c_opt = 0, c_fcl = 0, agree = 0;
  volatile bool sink = false;
  for (int w = 0; w < std::min(poses, 200); ++w) sink = sink ^ def_checker.isValid(ps[w]);  // warm
  for (size_t i = 0; i < ps.size(); ++i) {
    const RobotPose& p = ps[i];
    bool v_def = false, v_opt = false, hit = false;
    // The method that runs first pays for cold caches: rotate the order.
    for (int k = 0; k < 3; ++k) {
      const int m = static_cast<int>((i + k) % 3);
      const int64_t t = Clock::now();
      if (m == 0) {
        v_def = def_checker.isValid(p);
        t_def.push_back(static_cast<double>(Clock::now() - t) * 1e-3);
      } else if (m == 1) {
        v_opt = opt_checker.isValid(p);
        t_opt.push_back(static_cast<double>(Clock::now() - t) * 1e-3);
      } else {
        body.setTransform(fclTransform(rm, p));
        body.computeAABB();
        fcl::CollisionRequestd req;
        fcl::CollisionResultd result;
        fcl::collide(&tree, &body, req, result);
        hit = result.isCollision();
        t_fcl.push_back(static_cast<double>(Clock::now() - t) * 1e-3);
      }
    }
    c_def += !v_def;
    c_opt += !v_opt;
    c_fcl += hit;
    if (v_def) f_def.push_back(t_def.back());
    if (v_opt) f_opt.push_back(t_opt.back());
    if (!hit) f_fcl.push_back(t_fcl.back());
    agree += (!v_opt) == hit;
  }
  // Motions: from valid poses (default mode), 0.1 - 1.0 m in a random direction, random end yaw.
  std::vector<double> t_mot;
  int valid_motions = 0;
  for (size_t i = 0; i < ps.size() && static_cast<int>(t_mot.size()) < motions; ++i) {
    const RobotPose& a = ps[i];
    if (!def_checker.isValid(a)) continue;
    const double len = 0.1 + 0.9 * U(g), th = -kPi + 2 * kPi * U(g);
    RobotPose b(a.x + len * std::cos(th), a.y + len * std::sin(th), a.z, -kPi + 2 * kPi * U(g));
    if (rm.kind == RobotKind::kAerial)
      b.z = std::clamp(a.z + (U(g) - 0.5) * 0.6, rm.min_altitude_m, rm.max_altitude_m);
    const int64_t t = Clock::now();
    const bool ok = def_checker.isMotionValid(a, b);
    t_mot.push_back(static_cast<double>(Clock::now() - t) * 1e-3);
    valid_motions += ok;
  }
  Row r;
  r.map = map_name;
  r.robot = nr.name;
  r.poses = poses;
  r.collide_def = static_cast<double>(c_def) / poses;
  r.collide_opt = static_cast<double>(c_opt) / poses;
  r.collide_fcl = static_cast<double>(c_fcl) / poses;
  r.med_def = quantile(t_def, 0.5);
  r.p90_def = quantile(t_def, 0.9);
  r.med_opt = quantile(t_opt, 0.5);
  r.p90_opt = quantile(t_opt, 0.9);
  r.med_fcl = quantile(t_fcl, 0.5);
  r.p90_fcl = quantile(t_fcl, 0.9);
  r.free_def = quantile(f_def, 0.5);
  r.free_opt = quantile(f_opt, 0.5);
  r.free_fcl = quantile(f_fcl, 0.5);
  r.agree = agree;
  r.motion_med = quantile(t_mot, 0.5);
  r.motion_p90 = quantile(t_mot, 0.9);
  r.motion_valid = t_mot.empty() ? 0.0 : static_cast<double>(valid_motions) / t_mot.size();
  (void)sink;
  return r;
}

void usage() {
  std::printf(
      "usage: bench_collision [--poses N] [--motions N] [--seed S] [--cpu-time] [--map FILE.bt]\n"
      "  --poses N    random poses per map and robot (default 20000)\n"
      "  --motions N  isMotionValid queries per map and robot (default 2000)\n"
      "  --map FILE   the real map (default data/worlds/geb079.bt)\n"
      "  --cpu-time   time with the thread's CPU clock instead of the wall clock\n");
}

}  // namespace

int main(int argc, char** argv) {
  int poses = 20000, motions = 2000;
  uint64_t seed = 20150526;
  std::string bt = std::string(CSQMI_DATA_DIR) + "/worlds/geb079.bt";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        usage();
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--poses") {
      poses = std::atoi(next());
    } else if (a == "--motions") {
      motions = std::atoi(next());
    } else if (a == "--seed") {
      seed = std::strtoull(next(), nullptr, 10);
    } else if (a == "--map") {
      bt = next();
    } else if (a == "--cpu-time") {
      Clock::cpu_time = true;
    } else {
      usage();
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  if (poses < 1 || motions < 0) {
    usage();
    return 2;
  }
  struct NamedMap {
    std::string name;
    OccupancyMap map;
  };
  std::vector<NamedMap> maps;
  {
    const int64_t t0 = Clock::now();
    OccupancyMap m = csqmi::io::importBt(bt);
    std::printf("loaded %s: %.2f m cells, %zu known, %.2f s\n", bt.c_str(), m.resolution(),
                m.numKnown(), (Clock::now() - t0) * 1e-9);
    const auto slash = bt.find_last_of('/');
    maps.push_back({slash == std::string::npos ? bt : bt.substr(slash + 1), std::move(m)});
  }
  {
    const int64_t t0 = Clock::now();
    OccupancyMap m = syntheticOffice();
    std::printf("built synthetic office: 0.10 m cells, %zu known, %.2f s\n", m.numKnown(),
                (Clock::now() - t0) * 1e-9);
    maps.push_back({"office (synthetic)", std::move(m)});
  }
  std::printf("clock: %s; %d poses and up to %d motions per map and robot\n",
              Clock::cpu_time ? "thread CPU time" : "wall", poses, motions);
  std::vector<Row> rows;
  for (const auto& nm : maps) {
    double build_s = 0.0;
    const auto octree = fclOctreeOf(nm.map, &build_s);
    const fcl::CollisionObjectd tree_obj(octree);
    std::printf("%s: octomap + fcl::OcTree copy built in %.3f s\n", nm.name.c_str(), build_s);
    uint64_t s = seed;
    for (const auto& r : robots())
      rows.push_back(runOne(nm.name, nm.map, tree_obj, r, poses, motions, ++s));
  }
  std::printf(
      "\nisValid, us per query (median / p90); colliding fraction per method; ratio = FCL median "
      "/ csqmi median\n");
  std::printf("%-19s %-27s | %-21s | %-21s | %-21s | %-11s | %s\n", "map", "robot",
              "csqmi unknown=obst.", "csqmi optimistic", "fcl::OcTree (unk=free)", "ratio d / o",
              "opt=FCL");
  for (const auto& r : rows) {
    std::printf(
        "%-19s %-27s | %5.2f / %5.2f  %4.0f%% | %5.2f / %5.2f  %4.0f%% | %5.2f / %5.2f  %4.0f%% | "
        "%4.1fx %4.1fx | %d/%d\n",
        r.map.c_str(), r.robot.c_str(), r.med_def, r.p90_def, 100 * r.collide_def, r.med_opt,
        r.p90_opt, 100 * r.collide_opt, r.med_fcl, r.p90_fcl, 100 * r.collide_fcl,
        r.med_fcl / r.med_def, r.med_fcl / r.med_opt, r.agree, r.poses);
  }
  std::printf(
      "\nisValid on the poses each method finds free (a full scan, no early exit): median us\n");
  std::printf("%-19s %-27s | %-9s %-9s %-9s\n", "map", "robot", "csqmi d.", "csqmi o.", "fcl");
  for (const auto& r : rows)
    std::printf("%-19s %-27s | %9.2f %9.2f %9.2f\n", r.map.c_str(), r.robot.c_str(), r.free_def,
                r.free_opt, r.free_fcl);
  std::printf(
      "\nisMotionValid (unknown = obstacle), from valid poses, 0.1 - 1.0 m, us per query\n");
  std::printf("%-19s %-27s | %-9s %-9s %s\n", "map", "robot", "median", "p90", "valid");
  for (const auto& r : rows)
    std::printf("%-19s %-27s | %9.1f %9.1f %4.0f%%\n", r.map.c_str(), r.robot.c_str(), r.motion_med,
                r.motion_p90, 100 * r.motion_valid);
  return 0;
}
