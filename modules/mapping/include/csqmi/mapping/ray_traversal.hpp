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

/// Resumable form of forEachBeamCell: the same cells with the same entry and exit distances
/// (forEachBeamCell is built on it; tests/mapping checks that against a slab oracle,
/// tests/information checks the walker bit for bit against the former step loop), one per
/// advance(). For callers that walk ahead of their use of the cells (to prefetch the cells' storage
/// in chunks, see information::ActionEvaluator) or stop and resume.
///
///     BeamWalker w;
///     for (bool ok = w.start(origin, dir, max_range, res); ok; ok = w.advance())
///       use(w.key(), w.tEnter(), w.tExit());
class BeamWalker {
 public:
  /// Positions the walker on the origin's cell (entered at 0). False when the ray visits no cell
  /// (max_range not positive, origin outside the key range or not finite, dir not finite).
  bool start(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
             double resolution) {
    const double inv_res = 1.0 / resolution;
    if (!(max_range > 0.0) || !coordToKeyChecked(origin, inv_res, &key_) || !dir.allFinite()) {
      return false;
    }
    max_range_ = max_range;
    double t_max[3], t_delta[3];
    for (int i = 0; i < 3; ++i) {
      const int32_t ki = key_[i];
      if (dir[i] > 0.0) {
        step_[i] = 1;
        t_max[i] = ((ki + 1.0) * resolution - origin[i]) / dir[i];
        t_delta[i] = resolution / dir[i];
        left_[i] = int64_t{kKeyLimit} - 1 - ki;
      } else if (dir[i] < 0.0) {
        step_[i] = -1;
        t_max[i] = (ki * resolution - origin[i]) / dir[i];
        t_delta[i] = -resolution / dir[i];
        left_[i] = int64_t{ki} + kKeyLimit;
      } else {
        // Never crossed. The largest finite double rather than infinity so that the branch-free
        // update below (t += delta * 0) stays exact; such an axis is only ever selected when no
        // other crossing is finite, and then left_ = 0 ends the walk (as an infinite one would).
        step_[i] = 0;
        t_max[i] = std::numeric_limits<double>::max();
        t_delta[i] = std::numeric_limits<double>::max();
        left_[i] = 0;
      }
      if (t_max[i] < 0.0) t_max[i] = 0.0;  // origin exactly on a border
    }
    tx_ = t_max[0];
    ty_ = t_max[1];
    tz_ = t_max[2];
    dx_ = t_delta[0];
    dy_ = t_delta[1];
    dz_ = t_delta[2];
    t_enter_ = 0.0;
    selectAxis();
    return true;
  }
  /// Moves to the next cell; false (and the walker is spent) when its entry distance would be at
  /// or past max_range, or the key would leave the key range.
  bool advance() {
    const int dim = dim_;
    if (!(t_cross_ < max_range_)) return false;
    if (--left_[dim] < 0) return false;
    t_enter_ = t_cross_;
    // Branch-free step of the chosen axis (an if-chain here is an unpredictable branch on
    // diagonal rays): adding delta * 0 to the others leaves them bit-identical.
    const double sx = dim == 0 ? 1.0 : 0.0, sy = dim == 1 ? 1.0 : 0.0, sz = dim == 2 ? 1.0 : 0.0;
    tx_ += dx_ * sx;
    ty_ += dy_ * sy;
    tz_ += dz_ * sz;
    key_.x += dim == 0 ? step_[0] : 0;
    key_.y += dim == 1 ? step_[1] : 0;
    key_.z += dim == 2 ? step_[2] : 0;
    selectAxis();
    return true;
  }
  [[nodiscard]] const VoxelKey& key() const { return key_; }
  [[nodiscard]] double tEnter() const { return t_enter_; }
  /// Exit distance, capped at max_range.
  [[nodiscard]] double tExit() const { return t_cross_ < max_range_ ? t_cross_ : max_range_; }

 private:
  void selectAxis() {
    // detail::nearestAxis's tie rule (the later axis wins among equal crossings).
    const bool x_first = tx_ < ty_;
    const double t01 = x_first ? tx_ : ty_;
    const bool z_first = !(t01 < tz_);
    dim_ = z_first ? 2 : (x_first ? 0 : 1);
    t_cross_ = z_first ? tz_ : t01;
  }
  VoxelKey key_;
  int dim_ = 0;
  int32_t step_[3] = {0, 0, 0};
  int64_t left_[3] = {0, 0, 0};      ///< steps per axis before the key would leave the key range
  double tx_ = 0, ty_ = 0, tz_ = 0;  ///< next border crossing per axis
  double dx_ = 0, dy_ = 0, dz_ = 0;  ///< crossing spacing per axis
  double t_cross_ = 0.0;             ///< nearest crossing: this cell's (uncapped) exit
  double t_enter_ = 0.0, max_range_ = 0.0;
};

/// Visits the cells a ray from `origin` along the unit vector `dir` crosses, in order, while the
/// entry distance is below `max_range`: `visit(const VoxelKey&, double t_enter, double t_exit)`,
/// with t_exit capped at max_range. The first cell is the origin's, entered at 0. Stops early when
/// `visit` returns false, or before leaving the key range. Returns the number of cells visited.
/// Implemented on BeamWalker (1.03-1.10x faster than the former step loop with its if-chain axis
/// choice, bench_information --traversal-ab).
template <class F>
int64_t forEachBeamCell(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
                        double resolution, F&& visit) {
  BeamWalker w;
  int64_t count = 0;
  for (bool ok = w.start(origin, dir, max_range, resolution); ok; ok = w.advance()) {
    ++count;
    if (!detail::invokeContinue(visit, w.key(), w.tEnter(), w.tExit())) break;
  }
  return count;
}

}  // namespace csqmi::mapping
