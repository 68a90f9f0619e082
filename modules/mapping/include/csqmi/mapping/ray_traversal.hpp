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

namespace detail {
/// Crossing distances of the segment traversal in fixed point (2^-52 of the segment's length):
/// integer steps have one-cycle latency and add exactly, so the hot loop in the scan integrator
/// is fast, and every user of the traversal sees bit-identical decisions.
inline constexpr int64_t kFixedOne = int64_t{1} << 52;
/// "Never": larger than any reachable crossing, small enough that adding one more kFar cannot
/// overflow.
inline constexpr int64_t kFixedFar = int64_t{1} << 61;
[[nodiscard]] inline int64_t toFixed(double t) {
  if (!(t < 256.0)) return kFixedFar;  // also catches inf and NaN
  return t <= 0.0 ? 0 : static_cast<int64_t>(t * static_cast<double>(kFixedOne) + 0.5);
}

/// Set-up of forEachSegmentKey's traversal, shared with the scan integrator's dense loop.
struct SegmentDda {
  int64_t n = 0;            ///< steps from the origin cell to the end cell (Manhattan distance)
  int step[3] = {0, 0, 0};  ///< -1, 0, +1 per axis
  int64_t remaining[3] = {0, 0, 0};
  int64_t t_max[3] = {kFixedFar, kFixedFar, kFixedFar};    ///< next border crossing per axis
  int64_t t_delta[3] = {kFixedFar, kFixedFar, kFixedFar};  ///< crossing spacing per axis
};

[[nodiscard]] inline SegmentDda setupSegment(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& end, const VoxelKey& key_origin,
                                             const VoxelKey& key_end, double resolution) {
  SegmentDda d;
  const Eigen::Vector3d dir = end - origin;  // t in [0, 1] along the segment
  for (int i = 0; i < 3; ++i) {
    const int64_t diff = static_cast<int64_t>(key_end[i]) - key_origin[i];
    d.step[i] = diff > 0 ? 1 : (diff < 0 ? -1 : 0);
    d.remaining[i] = diff < 0 ? -diff : diff;
    d.n += d.remaining[i];
    if (d.step[i] != 0 && dir[i] != 0.0) {
      const double border =
          (static_cast<double>(key_origin[i]) + (d.step[i] > 0 ? 1.0 : 0.0)) * resolution;
      d.t_max[i] = toFixed((border - origin[i]) / dir[i]);
      d.t_delta[i] = toFixed(resolution / std::abs(dir[i]));
    }
  }
  return d;
}

/// Axis to step next: the nearest crossing, with OctoMap's tie-breaking; an axis whose crossings
/// are all used up is never chosen.
[[nodiscard]] inline int nextAxis(const SegmentDda& d) {
  const int a01 = d.t_max[0] < d.t_max[1] ? 0 : 1;
  int dim = d.t_max[a01] < d.t_max[2] ? a01 : 2;
  if (d.remaining[dim] == 0) dim = d.remaining[0] ? 0 : (d.remaining[1] ? 1 : 2);
  return dim;
}
}  // namespace detail

/// Visits the keys of the cells the segment origin -> end passes through, starting with
/// `key_origin` (the cell of `origin`) and stopping before `key_end` (the cell of `end`).
/// Visits nothing when both are the same cell. `visit(const VoxelKey&)`.
template <class F>
void forEachSegmentKey(const Eigen::Vector3d& origin, const Eigen::Vector3d& end,
                       const VoxelKey& key_origin, const VoxelKey& key_end, double resolution,
                       F&& visit) {
  detail::SegmentDda d = detail::setupSegment(origin, end, key_origin, key_end, resolution);
  if (d.n == 0) return;
  VoxelKey k = key_origin;
  visit(static_cast<const VoxelKey&>(k));
  for (int64_t s = 1; s < d.n; ++s) {
    const int dim = detail::nextAxis(d);
    k[dim] += d.step[dim];
    d.t_max[dim] += d.t_delta[dim];
    if (--d.remaining[dim] == 0) d.t_max[dim] = detail::kFixedFar;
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
