#pragma once
/// @file What the frontier tracker's two halves (the frontier set, frontiers.cpp; the clusters,
/// frontier_clusters.cpp) share: a small read cache of map blocks and the 6-neighbour directions.
#include <Eigen/Core>
#include <cstdint>

#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::planning::detail {

// Read cache of the last 16 blocks touched (direct-mapped by block key): the cells a frontier
// update reads are a changed cell and its 6 and 12 second neighbours, which straddle block borders
// often enough that OccupancyMap::ConstAccessor's single-block cache misses. Valid while the map
// is not written (the tracker only reads). Kept here rather than the map's CachedAccessor<4>,
// whose epoch check per read measured 5-7% slower on the frontier-set update (bench_frontiers).
class BlockCache {
 public:
  explicit BlockCache(const mapping::OccupancyMap& map) : map_(&map) {}
  [[nodiscard]] const float* findLogOdds(const mapping::VoxelKey& k) {
    if (!mapping::isValidKey(k)) return nullptr;
    const mapping::BlockKey bk = mapping::blockOf(k);
    Entry& e = entries_[(static_cast<uint32_t>(bk.x) * 0x9E3779B1u ^
                         static_cast<uint32_t>(bk.y) * 0x85EBCA77u ^
                         static_cast<uint32_t>(bk.z) * 0xC2B2AE3Du) >>
                        28];
    if (!e.valid || !(e.key == bk)) {
      e.key = bk;
      e.block = map_->findBlock(bk);
      e.valid = true;
    }
    if (!e.block) return nullptr;
    const float* v = e.block.cells() + mapping::cellIndexInBlock(k);
    return mapping::isKnownLogOdds(*v) ? v : nullptr;
  }

 private:
  struct Entry {
    mapping::BlockKey key;
    mapping::BlockView block;
    bool valid = false;
  };
  const mapping::OccupancyMap* map_;
  Entry entries_[16];
};

// Axis directions of neighbors6(): -x, +x, -y, +y, -z, +z.
inline const Eigen::Vector3d kDirs[6] = {{-1, 0, 0}, {1, 0, 0},  {0, -1, 0},
                                  {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};


}  // namespace csqmi::planning::detail
