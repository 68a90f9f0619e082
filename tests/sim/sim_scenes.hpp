#pragma once
// Hand-built scenes for the csqmi::sim tests: worlds whose geometry the tests know in closed form.
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "csqmi/core/robot_model.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/sim/world.hpp"

namespace csqmi::sim::test {

using mapping::VoxelKey;

/// Surface world with one wall: occupied cells with key x = wall_ix, y and z in [-half, half]
/// (cells), and free space around it up to `margin_m` (the world's bounds).
inline World wallWorld(double res, int wall_ix, int half, double margin_m) {
  std::vector<VoxelKey> cells;
  for (int z = -half; z <= half; ++z)
    for (int y = -half; y <= half; ++y) cells.emplace_back(wall_ix, y, z);
  SurfaceWorldOptions o;
  o.margin_m = margin_m;
  return World::fromOccupiedCells(cells, res, o, "wall");
}

/// A closed box room as an OctoMap-style map: free cells with keys in [lo, hi] (inclusive),
/// occupied walls one cell thick around them; everything else unknown.
inline mapping::OccupancyMap boxRoomMap(double res, const VoxelKey& lo, const VoxelKey& hi) {
  mapping::MapConfig mc;
  mc.resolution_m = res;
  mapping::OccupancyMap m(mc);
  const float f = m.logOddsParams().min, o = m.logOddsParams().max;
  for (int32_t z = lo.z - 1; z <= hi.z + 1; ++z)
    for (int32_t y = lo.y - 1; y <= hi.y + 1; ++y)
      for (int32_t x = lo.x - 1; x <= hi.x + 1; ++x) {
        const bool inside =
            x >= lo.x && x <= hi.x && y >= lo.y && y <= hi.y && z >= lo.z && z <= hi.z;
        m.setLogOdds(VoxelKey(x, y, z), inside ? f : o);
      }
  return m;
}

/// No gap filling: the truth is the map's.
inline MapWorldOptions noFill() {
  MapWorldOptions o;
  o.fill_unknown_gaps_m = 0.0;
  return o;
}

/// The optical pose of a camera at `p` looking along the world direction of yaw `yaw` (level),
/// written out by hand: optical z = forward, optical x = right = forward x up... (z up world):
/// forward f = (cos, sin, 0), right = (sin, -cos, 0), down = (0, 0, -1).
inline OpticalPose levelCamera(const Eigen::Vector3d& p, double yaw) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(std::sin(yaw), -std::cos(yaw), 0.0);  // optical x: right
  R.col(1) = Eigen::Vector3d(0.0, 0.0, -1.0);                      // optical y: down
  R.col(2) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);   // optical z: forward
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = p;
  return OpticalPose(T);
}

/// Entry and exit distance of a ray through a closed axis-aligned box (slab method); false when
/// it misses the box or the box lies behind the origin.
inline bool slab(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi, double* t0, double* t1) {
  double a = -1e300, b = 1e300;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (o[i] < lo[i] || o[i] > hi[i]) return false;
      continue;
    }
    double u = (lo[i] - o[i]) / d[i], v = (hi[i] - o[i]) / d[i];
    if (u > v) std::swap(u, v);
    a = std::max(a, u);
    b = std::min(b, v);
  }
  if (a > b || b < 0.0) return false;
  *t0 = std::max(a, 0.0);
  *t1 = b;
  return true;
}

}  // namespace csqmi::sim::test
