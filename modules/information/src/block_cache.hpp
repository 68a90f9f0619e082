#pragma once
// Private: the block cache of the information module's beam casts.
#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::information::detail {

/// The map's multi-block read accessor, 1024 blocks: the beams of a pose cross the same blocks
/// again and again (mapping::OccupancyMap::CachedAccessor says why and what it measured).
using BlockCache = mapping::OccupancyMap::CachedAccessor<10>;

}  // namespace csqmi::information::detail
