#pragma once
/// @file Map statistics: counts by state and Shannon entropy (Charrow et al. 2015, Sect. VI-C:
/// H[m] = -sum_i o_i log2 o_i + (1 - o_i) log2 (1 - o_i)).
#include <vector>

#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::mapping {

/// Statistics of a set of cells. Unknown cells count 1 bit each (p = 0.5).
struct RegionStats {
  size_t cells = 0;
  size_t unknown = 0;
  size_t free = 0;
  size_t occupied = 0;
  double entropy_bits = 0.0;
};

/// Entropy and counts over an explicit list of cells (duplicates count once per occurrence).
[[nodiscard]] RegionStats regionStats(const OccupancyMap& map, const std::vector<VoxelKey>& cells);

/// Entropy and counts over the box of keys [min_key, max_key] (inclusive), unknown cells included.
/// The box is clipped to the key range (cells outside it do not exist on the map; a box wholly
/// outside holds none). Cost O(min(blocks in the box, blocks stored)). Throws InvalidArgument
/// when min_key > max_key on some axis.
[[nodiscard]] RegionStats boxStats(const OccupancyMap& map, const VoxelKey& min_key,
                                   const VoxelKey& max_key);

/// Entropy and counts over the known cells only (the cells the map holds).
[[nodiscard]] RegionStats knownStats(const OccupancyMap& map);

}  // namespace csqmi::mapping
