#pragma once
/// @file Ground-truth worlds for simulated exploration (issue 7, item 1).
///
/// A World is the truth the simulated sensor sees and the simulated robot collides with: every
/// cell of a regular grid is free, occupied or unknown.
///
/// How unknown ground truth is treated (decided here; the same text belongs in the user docs):
///  - OctoMap worlds (.bt / .ot, e.g. data/worlds/geb079.bt): the cells the original robot never
///    observed are UNKNOWN, and unknown cells are SOLID, both for sensing (a ray stops at the first
///    unknown cell, as at a wall) and for collision (planning::CollisionChecker with unknown as
///    obstacle). Real building maps bound rooms with unknown cells (most walls were never hit at
///    every height): treating them as free would let the simulated robot see
///    and drive through walls wherever the map has a hole. A ray stopping at an unknown cell
///    returns a range like a wall does, so the map built online marks that cell occupied, but the
///    metrics never count it: the observable mask (observable.hpp) holds only known ground-truth
///    cells.
///  - Surface worlds (a voxel PCD, a mesh): the file gives occupied surfaces only. Every
///    non-occupied cell inside the world's bounds (the occupied cells' bounding box grown by
///    SurfaceWorldOptions::margin_m) is FREE; everything outside the bounds is solid (unknown).
///  - Exception (MapWorldOptions, on by default): unknown SLIVERS enclosed by free space on at
///    least two axes (runs of <= 0.5 m with free cells at both ends) become free. In geb079 the
///    original robot's own body left a 2-4 cell unknown trail down the middle of the corridor at
///    0.5-0.9 m; kept solid, it splits the corridor and the default ground robot reaches 26 m2 of
///    it instead of 55 m2 (aerial: 3952 instead of 13218 lattice poses). An unobserved wall is
///    bounded on one axis only, so it stays solid.
///  - Cells outside the grid are unknown, hence solid, in every world.
///
/// Storage: one byte per cell over the grid's bounds (geb079: 0.08 m, 487 x 187 x 39 cells, 3.6
/// MB), so a ray step is a few nanoseconds; plus the truth as an OccupancyMap (unknown absent) for
/// a planning::CollisionChecker over the truth.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "csqmi/core/robot_model.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/voxel_key.hpp"
#include "csqmi/planning/robot.hpp"

namespace csqmi::sim {

/// Ground truth of one cell. Stored as one byte; values are part of the cache format.
enum class Truth : uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };
[[nodiscard]] const char* toString(Truth t);

/// Options of the surface worlds (voxel PCD, mesh).
struct SurfaceWorldOptions {
  /// The world's bounds are the occupied cells' bounding box grown by this much on every side
  /// (rounded up to whole cells); the cells of the margin are free, so a building model with open
  /// doors or windows is surrounded by a band of free space rather than cut at its outer walls.
  double margin_m = 0.5;
  /// Limit on the number of grid cells (a corrupt or huge file must not exhaust memory).
  uint64_t max_cells = uint64_t{1} << 28;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

/// Options of the OctoMap worlds (.bt / .ot, fromMap).
struct MapWorldOptions {
  /// Unknown slivers enclosed by free space become free: an unknown cell is filled when, along
  /// at least fill_min_axes of the x, y and z axes, it lies in a run of unknown cells at most
  /// fill_unknown_gaps_m long (whole cells) whose two end neighbours are both FREE. 0 = keep every
  /// unknown cell solid. Such slivers are what the original robot's own body hid from its laser
  /// (data/worlds/geb079.bt has a 2-4 cell unknown trail along its corridor at 0.5-0.9 m and a
  /// 5 x 4 cell blob in its one gap past a corridor obstacle, which split the corridor for a ground
  /// robot). An unobserved wall is bounded on one axis only (its thickness; it extends in its
  /// plane and from floor to ceiling), so with fill_min_axes >= 2 it is never filled. One pass
  /// over the original truth (order-independent).
  double fill_unknown_gaps_m = 0.5;
  int fill_min_axes = 2;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

/// One solid cell found by World::castRayDetail.
struct RayHit {
  double t_enter_m = 0.0;  ///< Distance at which the ray enters the solid cell.
  double t_exit_m = 0.0;   ///< Distance at which it would leave it (not capped at max range).
  mapping::VoxelKey key;   ///< The solid cell (may lie outside the grid: unknown there).
  Truth truth = Truth::kUnknown;
};

/// Ground truth on a dense grid. Immutable after construction; every const member is thread-safe.
class World {
 public:
  /// OctoMap .bt (max-likelihood) or .ot, read by io::importBt (its errors: IoError, ParseError,
  /// OutOfRange). Free and occupied leaves are known cells, everything else unknown (solid).
  /// Throws InvalidArgument when the map has no known cell.
  [[nodiscard]] static World fromBt(const std::string& path, const MapWorldOptions& options = {});
  /// A voxel PCD: each point is the centre of an occupied cell of edge `resolution_m` (a point
  /// anywhere in a cell marks that cell). Surface-world semantics. Throws IoError / ParseError
  /// (io::readPcd), InvalidArgument for a bad resolution or a cloud without finite points.
  [[nodiscard]] static World fromVoxelPcd(const std::string& path, double resolution_m,
                                          const SurfaceWorldOptions& options = {});
  /// A triangle mesh (.stl binary or ascii, .ply ascii or binary, .obj; csqmi's own readers, see
  /// docs/sim.md "Mesh worlds" for the supported subset).
  /// Every cell whose closed cube touches a triangle is occupied (exact triangle-box overlap test,
  /// Akenine-Moeller 2001); polygons with more than 3 vertices are fanned into triangles.
  /// Surface-world semantics. Throws InvalidArgument for an unknown extension or resolution,
  /// IoError for a missing file, ParseError (file, line, problem) for malformed contents or a
  /// mesh without a non-degenerate triangle.
  [[nodiscard]] static World fromMesh(const std::string& path, double resolution_m,
                                      const SurfaceWorldOptions& options = {});
  /// By extension: .bt / .ot -> fromBt, .pcd -> fromVoxelPcd, .stl / .ply / .obj -> fromMesh
  /// (`resolution_m` is ignored for OctoMap files, which carry their own). Throws
  /// InvalidArgument for any other extension.
  [[nodiscard]] static World load(const std::string& path, double resolution_m = 0.1,
                                  const SurfaceWorldOptions& surface = {},
                                  const MapWorldOptions& map = {});

  /// OctoMap-world semantics from a map: known cells keep their state (occupied above the map's
  /// threshold), unknown cells are solid; the grid spans the known cells. For tests and
  /// programs that build worlds. Throws InvalidArgument when the map has no known cell.
  [[nodiscard]] static World fromMap(const mapping::OccupancyMap& map,
                                     const std::string& source = "map",
                                     const MapWorldOptions& options = {});
  /// Surface-world semantics from occupied cells. Throws InvalidArgument for an empty list or a
  /// bad resolution, OutOfRange for keys outside the key range or too many cells.
  [[nodiscard]] static World fromOccupiedCells(const std::vector<mapping::VoxelKey>& occupied,
                                               double resolution_m,
                                               const SurfaceWorldOptions& options = {},
                                               const std::string& source = "cells");

  // ---- the grid ----
  [[nodiscard]] double resolution() const { return resolution_m_; }
  /// Inclusive key range of the grid.
  [[nodiscard]] const mapping::VoxelKey& minKey() const { return min_key_; }
  [[nodiscard]] const mapping::VoxelKey& maxKey() const { return max_key_; }
  /// Metric bounds of the grid (outer faces of its border cells).
  [[nodiscard]] Eigen::AlignedBox3d bounds() const;
  /// Cells per axis.
  [[nodiscard]] const std::array<int64_t, 3>& dims() const { return dims_; }
  /// Where the world came from ("octomap:PATH", "pcd:PATH", "mesh:PATH", or the given source).
  [[nodiscard]] const std::string& source() const { return source_; }
  /// True for .bt / fromMap worlds (unknown inside the bounds is solid), false for surface worlds.
  [[nodiscard]] bool unknownInside() const { return unknown_inside_; }
  /// Unknown cells made free by MapWorldOptions' gap filling.
  [[nodiscard]] size_t numFilledGaps() const { return num_filled_; }

  // ---- truth queries ----
  /// Truth of a cell; kUnknown outside the grid.
  [[nodiscard]] Truth truth(const mapping::VoxelKey& k) const {
    const int64_t i = indexOf(k);
    return i < 0 ? Truth::kUnknown : static_cast<Truth>(cells_[static_cast<size_t>(i)]);
  }
  /// Occupied or unknown: what stops rays and bodies.
  [[nodiscard]] bool isSolid(const mapping::VoxelKey& k) const { return truth(k) != Truth::kFree; }
  /// Truth of the cell containing `p` (kUnknown when not finite or outside the grid).
  [[nodiscard]] Truth truthAt(const Eigen::Vector3d& p) const;
  /// Cell counts of the grid.
  [[nodiscard]] size_t numFree() const { return num_free_; }
  [[nodiscard]] size_t numOccupied() const { return num_occupied_; }
  /// A 64-bit hash of the truth (resolution, key range, every cell): the cache key of masks.
  [[nodiscard]] uint64_t contentHash() const { return content_hash_; }

  /// Distance from `origin` along the unit vector `dir` to the entry face of the first solid cell
  /// (0 when the origin's cell is solid), or nullopt when the ray reaches `max_range_m` first
  /// (no solid cell entered at a distance below max_range_m). The cells are those of
  /// mapping::forEachBeamCell, with its tie rule. Throws InvalidArgument for a non-finite origin,
  /// a direction that is not a finite unit vector (|norm - 1| <= 1e-6) or a NaN max_range_m.
  [[nodiscard]] std::optional<double> castRay(const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& dir, double max_range_m) const;
  /// As castRay, with the hit cell's exit distance, key and truth.
  [[nodiscard]] std::optional<RayHit> castRayDetail(const Eigen::Vector3d& origin,
                                                    const Eigen::Vector3d& dir,
                                                    double max_range_m) const;

  /// Walks a ray over the grid: visits the cells forEachBeamCell visits (same order, entry and
  /// exit distances, tie rule) while they are free, then stops at the first solid one, or when the
  /// next cell would be entered at or past `max_range_m`.
  /// `free_cell(int64_t index, double t_enter, double t_exit)` is called for each free cell
  /// (index into the grid, see indexOf); the return value reports the solid cell (t_exit not
  /// capped) or nullopt. Inline: the sensor and the observable mask run it ~1e9 times.
  /// Requires a finite origin and a finite unit `dir` (unchecked; castRay checks).
  template <class FreeCell>
  std::optional<RayHit> walkRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                double max_range_m, FreeCell&& free_cell) const;

  /// Flat index of a key in the grid (x fastest), or -1 outside.
  [[nodiscard]] int64_t indexOf(const mapping::VoxelKey& k) const {
    const int64_t lx = static_cast<int64_t>(k.x) - min_key_.x;
    const int64_t ly = static_cast<int64_t>(k.y) - min_key_.y;
    const int64_t lz = static_cast<int64_t>(k.z) - min_key_.z;
    if (static_cast<uint64_t>(lx) >= static_cast<uint64_t>(dims_[0]) ||
        static_cast<uint64_t>(ly) >= static_cast<uint64_t>(dims_[1]) ||
        static_cast<uint64_t>(lz) >= static_cast<uint64_t>(dims_[2])) {
      return -1;
    }
    return lx + dims_[0] * (ly + dims_[1] * lz);
  }
  /// Key of a flat index (0 <= index < number of cells).
  [[nodiscard]] mapping::VoxelKey keyOfIndex(int64_t index) const;
  /// The raw cells (Truth values, x fastest, then y, then z).
  [[nodiscard]] const std::vector<uint8_t>& cells() const { return cells_; }

  /// The truth as an occupancy map (known cells free / occupied at the clamped log-odds, unknown
  /// absent): hand it to planning::CollisionChecker (unknown as obstacle, the default) to collide
  /// with the truth. For surface worlds every free cell of the grid is stored.
  [[nodiscard]] const mapping::OccupancyMap& map() const { return map_; }

 private:
  World() = default;
  static World fromDense(double resolution_m, const mapping::VoxelKey& min_key,
                         const std::array<int64_t, 3>& dims, std::vector<uint8_t> cells,
                         bool unknown_inside, std::string source);
  void finish();

  double resolution_m_ = 0.1;
  mapping::VoxelKey min_key_, max_key_;
  std::array<int64_t, 3> dims_{0, 0, 0};
  std::vector<uint8_t> cells_;
  size_t num_free_ = 0, num_occupied_ = 0, num_filled_ = 0;
  uint64_t content_hash_ = 0;
  bool unknown_inside_ = true;
  std::string source_;
  mapping::OccupancyMap map_;
};

// ---- free poses, starts ----

/// The lattice of candidate robot poses that World-based helpers search (free starts, the
/// observable mask's pose grid).
struct PoseGridConfig {
  /// x, y lattice: positions ((i + 0.5) spacing, (j + 0.5) spacing) inside the world's bounds.
  /// Fine enough that a door a robot fits through always has a lattice line through it with the
  /// robot's slack (an 0.8 m door, a 0.54 m wide robot: 0.26 m).
  double spacing_m = 0.125;
  /// Ground robot: the base's z (the floor; the sensor sits at ground_base_z_m + mount height).
  /// data/worlds/geb079.bt has its floor cells just below z = 0.
  double ground_base_z_m = 0.0;
  /// Aerial robot: base altitudes from robot.min_altitude_m up to robot.max_altitude_m in these
  /// steps.
  double altitude_step_m = 0.5;
  /// Threads for the collision checks (0 = all hardware threads); the result does not depend on
  /// it.
  unsigned num_threads = 0;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

/// The collision-free lattice poses (yaw 0) that collision-free straight motions between lattice
/// neighbours (4-neighbours in x, y; aerial also the levels above and below) connect to the
/// LARGEST such component: where a robot started anywhere in the building's main free space can
/// go. Isolated free pockets of a real map (free cells seen through a window, outside the walls)
/// are excluded. Collision: planning::CollisionChecker over World::map(), unknown as obstacle.
class ReachablePoses {
 public:
  /// Throws InvalidArgument for an invalid robot or config.
  ReachablePoses(const World& world, const planning::RobotModel& robot,
                 const PoseGridConfig& config = {});

  /// The poses of the component, in lattice order (z, then y, then x ascending), yaw 0.
  [[nodiscard]] const std::vector<RobotPose>& poses() const { return poses_; }
  /// Lattice indices (i, j, level) of poses()[n].
  [[nodiscard]] const std::vector<std::array<int32_t, 3>>& latticeIndices() const {
    return lattice_;
  }
  [[nodiscard]] bool empty() const { return poses_.empty(); }
  /// Every collision-free lattice pose (any component), lattice order, with its lattice indices.
  [[nodiscard]] const std::vector<RobotPose>& validPoses() const { return valid_poses_; }
  [[nodiscard]] const std::vector<std::array<int32_t, 3>>& validLatticeIndices() const {
    return valid_lattice_;
  }
  /// True when the nearest lattice point to `pose` (same level for aerial, nearest level) is in
  /// the component: a start there can reach the rest of it.
  [[nodiscard]] bool contains(const RobotPose& pose) const;
  /// The "free start" rule: the pose of the component whose sensor cell has
  /// the largest fraction of free cells in a square of half side `half_width_m` around it (at the
  /// sensor's height; ties: the first in lattice order), yaw 0. nullopt when empty().
  [[nodiscard]] std::optional<RobotPose> mostOpen(double half_width_m = 0.6) const;
  /// Start number `seed` for `csqmi compare`: a pose of the component drawn uniformly (the
  /// position) with a uniform yaw, from a generator seeded by `seed` alone (start i never depends
  /// on how many starts are drawn), collision-free at that yaw. nullopt when empty().
  [[nodiscard]] std::optional<RobotPose> randomStart(uint64_t seed) const;

  [[nodiscard]] const PoseGridConfig& config() const { return config_; }
  [[nodiscard]] const planning::RobotModel& robot() const { return robot_; }
  [[nodiscard]] const World& world() const { return *world_; }
  /// Number of lattice levels (1 for ground robots) and their base z.
  [[nodiscard]] const std::vector<double>& levels() const { return levels_z_; }

 private:
  const World* world_;
  planning::RobotModel robot_;
  PoseGridConfig config_;
  std::vector<double> levels_z_;
  int64_t i0_ = 0, j0_ = 0, ni_ = 0, nj_ = 0;  // lattice x, y index range
  std::vector<RobotPose> poses_;
  std::vector<std::array<int32_t, 3>> lattice_;
  std::vector<RobotPose> valid_poses_;
  std::vector<std::array<int32_t, 3>> valid_lattice_;
  std::vector<uint8_t> member_;  // per lattice point: in the component
};

// ---- inline implementation ----

template <class FreeCell>
std::optional<RayHit> World::walkRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                     double max_range_m, FreeCell&& free_cell) const {
  if (!(max_range_m > 0.0)) return std::nullopt;
  const double res = resolution_m_;
  mapping::VoxelKey key;
  if (!mapping::coordToKeyChecked(origin, 1.0 / res, &key)) {
    return RayHit{0.0, 0.0, key, Truth::kUnknown};  // outside the key range: unknown, solid
  }
  // The set-up arithmetic of mapping::BeamWalker, so that both visit bit-identical cells with
  // bit-identical distances (adding 0.0 to the axes not stepped leaves them unchanged).
  double t_max[3], t_delta[3];
  int64_t stride[3], left[3];
  int step[3];
  const int64_t strides[3] = {1, dims_[0], dims_[0] * dims_[1]};
  const int64_t local[3] = {static_cast<int64_t>(key.x) - min_key_.x,
                            static_cast<int64_t>(key.y) - min_key_.y,
                            static_cast<int64_t>(key.z) - min_key_.z};
  for (int i = 0; i < 3; ++i) {
    const int32_t ki = key[i];
    if (dir[i] > 0.0) {
      t_max[i] = ((ki + 1.0) * res - origin[i]) / dir[i];
      t_delta[i] = res / dir[i];
      step[i] = 1;
      left[i] = dims_[i] - 1 - local[i];
    } else if (dir[i] < 0.0) {
      t_max[i] = (ki * res - origin[i]) / dir[i];
      t_delta[i] = -res / dir[i];
      step[i] = -1;
      left[i] = local[i];
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
      step[i] = 0;
      left[i] = std::numeric_limits<int64_t>::max();
    }
    stride[i] = step[i] * strides[i];
    if (t_max[i] < 0.0) t_max[i] = 0.0;
  }
  // Registers, branch-free axis choice: twice as fast as indexing t_max[dim] (the store-to-load
  // round trip sits on the loop-carried chain).
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  const double dx = t_delta[0], dy = t_delta[1], dz = t_delta[2];
  int64_t lx = left[0], ly = left[1], lz = left[2];
  const auto nearest = [&](bool* x_first, bool* z_first) {
    // mapping::BeamWalker's tie rule: among equal crossings the later axis wins.
    *x_first = tx < ty;
    const double t01 = *x_first ? tx : ty;
    *z_first = !(t01 < tz);
    return *z_first ? tz : t01;
  };
  int64_t index = indexOf(key);
  bool x_first, z_first;
  double t_cross = nearest(&x_first, &z_first);
  if (index < 0) return RayHit{0.0, t_cross, key, Truth::kUnknown};
  const uint8_t* cells = cells_.data();
  double t_enter = 0.0;
  while (true) {
    const uint8_t v = cells[index];
    if (v != static_cast<uint8_t>(Truth::kFree)) {
      return RayHit{t_enter, t_cross, keyOfIndex(index), static_cast<Truth>(v)};
    }
    free_cell(index, t_enter, t_cross < max_range_m ? t_cross : max_range_m);
    if (!(t_cross < max_range_m)) return std::nullopt;
    t_enter = t_cross;
    const bool sx = !z_first && x_first, sy = !z_first && !x_first, sz = z_first;
    tx += sx ? dx : 0.0;
    ty += sy ? dy : 0.0;
    tz += sz ? dz : 0.0;
    lx -= sx;
    ly -= sy;
    lz -= sz;
    if ((lx | ly | lz) < 0) {
      // The next cell is outside the grid: unknown, solid.
      mapping::VoxelKey k = keyOfIndex(index);
      const int dim = sx ? 0 : (sy ? 1 : 2);
      k[dim] += step[dim];
      bool xf, zf;
      return RayHit{t_enter, nearest(&xf, &zf), k, Truth::kUnknown};
    }
    index += sx ? stride[0] : (sy ? stride[1] : stride[2]);
    t_cross = nearest(&x_first, &z_first);
  }
}

}  // namespace csqmi::sim
