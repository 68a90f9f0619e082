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
#include <memory>
#include <vector>

#include "csqmi/core/pose.hpp"
#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::mapping {

/// How scans are integrated. The defaults are those of `csqmi map` (one set for the library and
/// the command line): the paper's RGB-D range and every core.
struct IntegratorConfig {
  /// Space is cleared up to this range; points beyond it mark no hit. Default 4.5 m, the paper's
  /// RGB-D z_max (Charrow et al. 2015, Sect. VI). <= 0 (e.g. -1): unlimited, OctoMap's
  /// insertPointCloud default (maxrange = -1), e.g. for lidars.
  double max_range_m = 4.5;
  double min_range_m = 0.0;           ///< Points nearer than this to the sensor are dropped.
  bool discretize = false;            ///< One ray per distinct endpoint voxel.
  bool record_changed_cells = false;  ///< Keep the list of cells the last scan updated.
  /// OpenMP threads for the per-point pass and ray casting. 0 (default): every core available to
  /// the process (OMP_NUM_THREADS when set, else the CPUs of its affinity mask; csqmi's one
  /// meaning of a thread count, docs/internal.md). Scans under 20,000 points use one thread.
  /// The map is bit-identical for every value: marks are idempotent and the map update itself is
  /// single-threaded. Set 1 when integrating from several threads of your own. At most 256.
  unsigned num_threads = 0;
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
  /// non-finite pose or one whose rotation is not a proper rotation (zero, scaled, reflecting),
  /// and OutOfRange when the origin or a point lies outside the key range; in every case the map
  /// is left unchanged.
  ScanStats integrate(const float* points, size_t count, size_t stride_floats, const Pose& T_W_S);
  ScanStats integrate(const std::vector<Eigen::Vector3f>& S_points, const Pose& T_W_S) {
    return integrate(S_points.empty() ? nullptr : S_points.front().data(), S_points.size(), 3,
                     T_W_S);
  }
  /// As integrate, for points already in the WORLD frame seen from the sensor origin `W_origin`
  /// (world): the points are read in place (no transformed copy), every ray starts at
  /// `W_origin`. The same map as integrate() with T_W_S = the translation W_origin and the
  /// points W_p - W_origin wherever that subtraction is exact in float. Throws InvalidArgument
  /// for a non-finite origin, OutOfRange as integrate().
  ScanStats integrateWorld(const float* W_points, size_t count, size_t stride_floats,
                           const Eigen::Vector3d& W_origin);

  /// Cells updated by the last scan (only with record_changed_cells).
  [[nodiscard]] const std::vector<VoxelKey>& changedCells() const { return changed_; }
  [[nodiscard]] const IntegratorConfig& config() const { return config_; }

 private:
  // Trivially default-constructible (no VoxelKey, whose members are zero-initialised), so the
  // per-point arrays below are allocated without writing a byte.
  struct Ray {
    Eigen::Vector3d end;
    int32_t key[3];
    bool hit;
    [[nodiscard]] VoxelKey voxelKey() const { return {key[0], key[1], key[2]}; }
  };
  struct RawKey {
    int32_t x, y, z;
  };
  // A grow-only array whose elements are default-initialised (left unwritten) on growth.
  template <class T>
  class ScratchArray {
   public:
    void ensure(size_t n) {
      if (n <= size_) return;
      data_.reset(new T[n]);
      size_ = n;
    }
    [[nodiscard]] T* data() { return data_.get(); }
    T& operator[](size_t i) { return data_[i]; }

   private:
    std::unique_ptr<T[]> data_;
    size_t size_ = 0;
  };
  // What the per-point passes need of one scan.
  struct Geometry {
    const float* points = nullptr;
    size_t stride = 3;
    Eigen::Matrix3d R;
    Eigen::Vector3d origin;  // where every ray starts (world)
    Eigen::Vector3d offset;  // translation applied to the points: world = R * point + offset
    double res = 0.1, max_range = 0.0, min_range_sq = 0.0, max_range_sq = 0.0;
    bool limited = false;
  };
  // One unit of parallel work: points [begin, begin + kChunkPoints) and their rays, stored at
  // rays_[begin, begin + rays).
  struct Chunk {
    size_t begin = 0;
    size_t rays = 0;
    ScanStats stats;
    VoxelKey lo, hi;  // bounds of the keys of its rays
    size_t first_bad = 0;
    Eigen::Vector3d bad_point;  // the first point (or ray end) outside the key range
    void reset(size_t first_point);
    void include(const VoxelKey& k);
  };
  [[nodiscard]] unsigned threadsFor(size_t count) const;
  [[nodiscard]] Geometry geometry(const Pose& T_W_S, const float* points,
                                  size_t stride_floats) const;
  ScanStats integrateGeometry(const Geometry& g, size_t count);
  bool makeRay(const Geometry& g, const Eigen::Vector3d& p, Ray* r, ScanStats* st,
               bool* key_ok) const;
  void rayPass(const Geometry& g, size_t chunk, size_t count);
  void discretizePass(const Geometry& g, size_t count, unsigned threads);
  bool keyOne(const Geometry& g, Chunk& ch, size_t i);
  bool keyRange(const Geometry& g, Chunk& ch, size_t end);
  void applyScratch(ScanStats* stats);
  void applyMark(Block& block, int cell, uint8_t mark, ScanStats* stats);
  void markDense(const Eigen::Vector3d& origin, const VoxelKey& key_origin, size_t begin,
                 size_t end);
  void insertDiscretized(const VoxelKey& k, bool* inserted);

  OccupancyMap* map_;
  IntegratorConfig config_;
  // Every buffer below keeps its size across scans (grown, never shrunk or re-zeroed), so a
  // warm integrator allocates nothing per scan.
  ScratchArray<Ray> rays_;  // slots for one ray per point
  std::vector<Chunk> chunks_;
  ScratchArray<RawKey> point_keys_;  // discretize: each point's key
  std::vector<uint8_t> seen_grid_;   // discretize: per-scan stamps over the points' key box
  uint8_t seen_stamp_ = 0;
  std::vector<uint8_t> scratch_;  // per-scan marks: 1 = miss, 2 = hit
  VoxelKey scratch_min_;          // block-aligned lower corner of the scratch box
  int64_t scratch_dims_[3] = {0, 0, 0};
  std::vector<uint64_t> seen_;  // discretize, huge boxes: set of packed keys (open addressing)
  size_t seen_size_ = 0;
  std::vector<VoxelKey> changed_;
};

}  // namespace csqmi::mapping
