#pragma once
/// @file Integration of range scans into an OccupancyMap (Charrow et al. 2015, eq. 1-2).
///
/// Semantics are OctoMap's insertPointCloud(): one ray per point from the sensor origin; every cell
/// on the ray before the endpoint's cell is a miss, the endpoint's cell a hit. Per scan, each cell
/// is updated at most once, and a hit wins over a miss. Points farther than max range clear space
/// up to max range and mark no hit; points nearer than min range and non-finite points are dropped
/// and counted. With `discretize`, points are first snapped to the centres of their distinct
/// endpoint cells (OctoMap's discretize = true): one ray per distinct endpoint voxel.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "csqmi/core/pose.hpp"
#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::mapping {

struct IntegratorConfig {
  double max_range_m = -1.0;          ///< <= 0: unlimited (OctoMap's maxrange = -1).
  double min_range_m = 0.0;           ///< Points nearer than this to the sensor are dropped.
  bool discretize = false;            ///< One ray per distinct endpoint voxel.
  bool record_changed_cells = false;  ///< Keep the list of cells the last scan updated.
  /// Threads that cast rays (0 = all hardware threads). The result does not depend on it: marks
  /// are idempotent and the map update itself is single-threaded.
  unsigned num_threads = 1;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

/// What one scan did.
struct ScanStats {
  size_t points_in = 0;            ///< Points given.
  size_t points_used = 0;          ///< Rays cast (after discretisation, if on).
  size_t dropped_nonfinite = 0;    ///< NaN or inf coordinates.
  size_t dropped_min_range = 0;    ///< Nearer than min_range_m.
  size_t truncated_max_range = 0;  ///< Beyond max range: cleared up to max range, no hit.
  size_t cells_free = 0;           ///< Cells updated as misses.
  size_t cells_occupied = 0;       ///< Cells updated as hits.
  ScanStats& operator+=(const ScanStats& o);
};

class ScanIntegrator {
 public:
  /// Throws InvalidArgument when `config` is invalid.
  ScanIntegrator(OccupancyMap& map, const IntegratorConfig& config);

  /// Integrates points given in the sensor frame with sensor-to-world pose T_W_S; the sensor
  /// origin is T_W_S's translation. `points` holds `count` xyz triples spaced `stride_floats`
  /// floats apart (3 for packed xyz; e.g. 4 or 8 for PCL point types). Throws InvalidArgument for a
  /// non-finite pose and OutOfRange when the origin or a point lies outside the key range; in both
  /// cases the map is left unchanged.
  ScanStats integrate(const float* points, size_t count, size_t stride_floats, const Pose& T_W_S);
  ScanStats integrate(const std::vector<Eigen::Vector3f>& S_points, const Pose& T_W_S) {
    return integrate(S_points.empty() ? nullptr : S_points.front().data(), S_points.size(), 3,
                     T_W_S);
  }

  /// Cells updated by the last scan (only with record_changed_cells).
  [[nodiscard]] const std::vector<VoxelKey>& changedCells() const { return changed_; }
  [[nodiscard]] const IntegratorConfig& config() const { return config_; }

 private:
  struct Ray {
    Eigen::Vector3d end;
    VoxelKey key;
    bool hit;
  };
  void applyScratch(ScanStats* stats);
  void applyMark(Block& block, int cell, uint8_t mark, ScanStats* stats);
  void markDense(const Eigen::Vector3d& origin, const VoxelKey& key_origin, size_t begin,
                 size_t end);
  void insertDiscretized(const VoxelKey& k, bool* inserted);

  OccupancyMap* map_;
  IntegratorConfig config_;
  std::vector<Ray> rays_;
  std::vector<uint8_t> scratch_;  // per-scan marks: 1 = miss, 2 = hit
  VoxelKey scratch_min_;          // block-aligned lower corner of the scratch box
  int64_t scratch_dims_[3] = {0, 0, 0};
  std::vector<uint64_t> seen_;  // discretisation set (open addressing of packed keys)
  size_t seen_size_ = 0;
  std::vector<VoxelKey> changed_;
};

}  // namespace csqmi::mapping
