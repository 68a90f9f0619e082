#pragma once
// Private: the collision checker's broadphase, the map side of a query: the key range of a shape,
// the cell states over it (ObstacleLookup), and shapeCollides, which classifies the cells of the
// range by their centre's distance to the shape and hands the shell between (merged into boxes)
// to FclBody. collision.hpp describes the method.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

#include "collision_shape.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/voxel_key.hpp"
#include "csqmi/planning/collision.hpp"

namespace csqmi::planning::collision_detail {

// Largest block window (blocks) fetched up front for one query; larger queries use the hash.
inline constexpr int kMaxWindowBlocks = 256;

/// Inclusive key range of the cells that overlap `box` by more than kContactSlack_m on every
/// axis (cells that only touch it are left out).
struct KeyRange {
  int64_t lo[3], hi[3];
  [[nodiscard]] bool insideKeyLimits() const {
    for (int i = 0; i < 3; ++i)
      if (lo[i] < -mapping::kKeyLimit || hi[i] >= mapping::kKeyLimit) return false;
    return true;
  }
  /// Clips to the valid keys; false when nothing is left.
  bool clip() {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::max<int64_t>(lo[i], -mapping::kKeyLimit);
      hi[i] = std::min<int64_t>(hi[i], mapping::kKeyLimit - 1);
      if (lo[i] > hi[i]) return false;
    }
    return true;
  }
};

/// The key range of the cells that overlap `box` (see KeyRange); `inv_res` = 1 / resolution.
[[nodiscard]] KeyRange keyRangeOf(const Eigen::AlignedBox3d& box, double inv_res);

/// What a cell is to the checker.
enum : int { kNotObstacle = 0, kOccupiedCell = 1, kUnknownCell = 2 };

[[nodiscard]] inline CollisionStatus statusOf(int cls) {
  return cls == kOccupiedCell ? CollisionStatus::kOccupied : CollisionStatus::kUnknown;
}

/// Reads cell states over one query's key range: the blocks of the range are fetched once (map
/// and free volume), so each cell costs an index computation. One per query, on the stack.
class ObstacleLookup {
 public:
  ObstacleLookup(const mapping::OccupancyMap& map, const FreeVolume* fv, bool unknown_is_obstacle,
                 const KeyRange& range);

  /// kNotObstacle, kOccupiedCell or kUnknownCell. `k` must be a valid key inside the range.
  [[nodiscard]] int classify(const mapping::VoxelKey& k) const {
    const int cell = mapping::cellIndexInBlock(k);
    const float* b;
    const FreeVolume::BlockMask* mask = nullptr;
    if (window_) {
      const int i = windowIndex(k);
      b = blocks_[i];
      if (fv_ != nullptr) mask = masks_[i];
    } else {
      b = cellsOf(map_.findBlock(mapping::blockOf(k)));
      if (fv_ != nullptr) mask = fv_->findBlock(mapping::packBlockKey(mapping::blockOf(k)));
    }
    int cls;
    const float v = b != nullptr ? b[cell] : std::numeric_limits<float>::quiet_NaN();
    if (mapping::isKnownLogOdds(v)) {
      if (!(v > occupied_)) return kNotObstacle;
      cls = kOccupiedCell;
    } else {
      if (!unknown_is_obstacle_) return kNotObstacle;
      cls = kUnknownCell;
    }
    // The robot's own volume is free by definition (issue 6, item 5).
    if (mask != nullptr && (((*mask)[cell >> 6] >> (cell & 63)) & 1u)) return kNotObstacle;
    return cls;
  }

 private:
  static const float* cellsOf(mapping::BlockView v) { return v ? v.cells() : nullptr; }
  [[nodiscard]] int windowIndex(const mapping::VoxelKey& k) const {
    const int32_t bx = (k.x >> mapping::kBlockBits) - b0_[0];
    const int32_t by = (k.y >> mapping::kBlockBits) - b0_[1];
    const int32_t bz = (k.z >> mapping::kBlockBits) - b0_[2];
    return (bz * nb_[1] + by) * nb_[0] + bx;
  }

  const mapping::OccupancyMap& map_;
  const FreeVolume* fv_;
  bool unknown_is_obstacle_;
  float occupied_;
  int32_t b0_[3];
  int32_t nb_[3];
  bool window_ = false;
  // The log-odds of each block of the window (BlockView::cells), nullptr where the map holds no
  // block: a plain array, left uninitialised beyond the window (a query builds one).
  std::array<const float*, kMaxWindowBlocks> blocks_;
  std::array<const FreeVolume::BlockMask*, kMaxWindowBlocks> masks_;
};

/// Everything a query needs; built per call on the stack.
struct Query {
  const mapping::OccupancyMap& map;
  const FreeVolume* fv;
  bool unknown_is_obstacle;
  double res;
  double inv_res;
};

/// True when the shape touches an obstacle cell; names one in `report` when given.
bool shapeCollides(const Query& q, const Shape& s, CollisionReport* report);

}  // namespace csqmi::planning::collision_detail
