#pragma once
/// @file Exact voxel traversal (Amanatides & Woo 1987, "A Fast Voxel Traversal Algorithm").
///
/// Two forms:
///  - forEachSegmentKey: the cells of a segment from an origin cell up to, but excluding, the end
///    cell (OctoMap's computeRayKeys semantics). It takes exactly |dx|+|dy|+|dz| - 1 steps after
///    the origin cell, so it always ends next to the end cell whatever the rounding.
///  - forEachBeamCell: the cells a ray from `origin` along a unit direction crosses up to
///    `max_range`, with the distance at which the ray enters and leaves each cell.
/// Ties (the ray passes exactly through an edge or corner) step the axis OctoMap steps: x before
/// y before z only when strictly smaller, i.e. among equal crossing distances the later axis wins.
#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <type_traits>

#include "csqmi/mapping/voxel_key.hpp"

namespace csqmi::mapping {

namespace detail {
/// Axis whose next crossing is nearest, with OctoMap's tie-breaking.
inline int nearestAxis(const double t_max[3]) {
  if (t_max[0] < t_max[1]) return t_max[0] < t_max[2] ? 0 : 2;
  return t_max[1] < t_max[2] ? 1 : 2;
}

template <class F, class... Args>
inline bool invokeContinue(F& f, Args&&... args) {
  if constexpr (std::is_same_v<std::invoke_result_t<F&, Args...>, void>) {
    f(std::forward<Args>(args)...);
    return true;
  } else {
    return static_cast<bool>(f(std::forward<Args>(args)...));
  }
}
}  // namespace detail

/// Visits the keys of the cells the segment origin -> end passes through, starting with
/// `key_origin` (the cell of `origin`) and stopping before `key_end` (the cell of `end`).
/// Visits nothing when both are the same cell. `visit(const VoxelKey&)`.
template <class F>
void forEachSegmentKey(const Eigen::Vector3d& origin, const Eigen::Vector3d& end,
                       const VoxelKey& key_origin, const VoxelKey& key_end, double resolution,
                       F&& visit) {
  const int64_t n = std::llabs(static_cast<int64_t>(key_end.x) - key_origin.x) +
                    std::llabs(static_cast<int64_t>(key_end.y) - key_origin.y) +
                    std::llabs(static_cast<int64_t>(key_end.z) - key_origin.z);
  if (n == 0) return;
  const Eigen::Vector3d dir = end - origin;
  int step[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    step[i] = key_end[i] > key_origin[i] ? 1 : (key_end[i] < key_origin[i] ? -1 : 0);
    if (step[i] != 0 && dir[i] != 0.0) {
      const double border =
          (static_cast<double>(key_origin[i]) + (step[i] > 0 ? 1.0 : 0.0)) * resolution;
      t_max[i] = (border - origin[i]) / dir[i];
      t_delta[i] = resolution / std::abs(dir[i]);
    } else {
      t_max[i] = std::numeric_limits<double>::infinity();
      t_delta[i] = std::numeric_limits<double>::infinity();
    }
  }
  VoxelKey k = key_origin;
  visit(static_cast<const VoxelKey&>(k));
  for (int64_t s = 1; s < n; ++s) {
    int dim = detail::nearestAxis(t_max);
    if (!std::isfinite(t_max[dim])) {
      // Rounding put every remaining crossing at infinity; step any axis not yet at the end.
      dim = k.x != key_end.x ? 0 : (k.y != key_end.y ? 1 : 2);
    }
    k[dim] += step[dim];
    t_max[dim] += t_delta[dim];
    if (k[dim] == key_end[dim]) t_max[dim] = std::numeric_limits<double>::infinity();
    visit(static_cast<const VoxelKey&>(k));
  }
}

/// Visits the cells a ray from `origin` along the unit vector `dir` crosses, in order, while the
/// entry distance is below `max_range`: `visit(const VoxelKey&, double t_enter, double t_exit)`,
/// with t_exit capped at max_range. The first cell is the origin's, entered at 0. Stops early when
/// `visit` returns false, or before leaving the key range. Returns the number of cells visited.
template <class F>
int64_t forEachBeamCell(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
                        double resolution, F&& visit) {
  const double inv_res = 1.0 / resolution;
  VoxelKey k;
  if (!(max_range > 0.0) || !coordToKeyChecked(origin, inv_res, &k) || !dir.allFinite()) return 0;
  int step[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    if (dir[i] > 0.0) {
      step[i] = 1;
      t_max[i] = ((k[i] + 1.0) * resolution - origin[i]) / dir[i];
      t_delta[i] = resolution / dir[i];
    } else if (dir[i] < 0.0) {
      step[i] = -1;
      t_max[i] = (k[i] * resolution - origin[i]) / dir[i];
      t_delta[i] = -resolution / dir[i];
    } else {
      step[i] = 0;
      t_max[i] = std::numeric_limits<double>::infinity();
      t_delta[i] = std::numeric_limits<double>::infinity();
    }
    if (t_max[i] < 0.0) t_max[i] = 0.0;  // origin exactly on a border
  }
  double t_enter = 0.0;
  int64_t count = 0;
  while (t_enter < max_range) {
    const int dim = detail::nearestAxis(t_max);
    const double t_exit = std::min(t_max[dim], max_range);
    ++count;
    if (!detail::invokeContinue(visit, static_cast<const VoxelKey&>(k), t_enter, t_exit)) break;
    if (!std::isfinite(t_max[dim])) break;
    t_enter = t_max[dim];
    k[dim] += step[dim];
    if (k[dim] < -kKeyLimit || k[dim] >= kKeyLimit) break;
    t_max[dim] += t_delta[dim];
  }
  return count;
}

}  // namespace csqmi::mapping
