#include "csqmi/mapping/map_stats.hpp"

#include <algorithm>
#include <cstdint>
#include <sstream>

#include "csqmi/core/error.hpp"

namespace csqmi::mapping {

namespace {
void addKnown(const OccupancyMap& map, float l, RegionStats* s) {
  if (map.stateOfLogOdds(l) == CellState::kOccupied)
    ++s->occupied;
  else
    ++s->free;
  s->entropy_bits += cellEntropyBits(probabilityFromLogOdds(l));
}
}  // namespace

RegionStats regionStats(const OccupancyMap& map, const std::vector<VoxelKey>& cells) {
  RegionStats s;
  OccupancyMap::ConstAccessor acc(map);
  for (const VoxelKey& k : cells) {
    ++s.cells;
    const float* v = acc.findLogOdds(k);
    if (v == nullptr) {
      ++s.unknown;
      s.entropy_bits += 1.0;
    } else {
      addKnown(map, *v, &s);
    }
  }
  return s;
}

RegionStats boxStats(const OccupancyMap& map, const VoxelKey& min_key, const VoxelKey& max_key) {
  for (int a = 0; a < 3; ++a) {
    if (min_key[a] > max_key[a]) {
      std::ostringstream os;
      os << "boxStats: min key exceeds max key on axis "
         << "xyz"[a] << " (" << min_key[a] << " > " << max_key[a] << ")";
      throw InvalidArgument(os.str());
    }
  }
  // Cells outside the key range do not exist on the map (it can neither store nor query them):
  // clip the box to the key range. Before, extents of int32-extreme boxes overflowed (undefined
  // behaviour) and the cell count wrapped around size_t.
  VoxelKey lo = min_key, hi = max_key;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(lo[a], -kKeyLimit);
    hi[a] = std::min(hi[a], kKeyLimit - 1);
    if (lo[a] > hi[a]) return RegionStats{};  // the box holds no cell of the key range
  }
  RegionStats s;
  s.cells = 1;  // at most (2^21)^3 = 2^63: fits
  for (int a = 0; a < 3; ++a) s.cells *= static_cast<size_t>(int64_t{hi[a]} - lo[a] + 1);
  size_t known = 0;
  auto addBlock = [&](const BlockView& b) {
    if (b.numKnown() == 0) return;
    const float* cells = b.cells();
    for (int c = 0; c < kBlockCells; ++c) {
      const float v = cells[c];
      if (!isKnownLogOdds(v)) continue;
      const VoxelKey k = keyOf(b.key(), c);
      if (k.x < lo.x || k.x > hi.x || k.y < lo.y || k.y > hi.y || k.z < lo.z || k.z > hi.z) {
        continue;
      }
      ++known;
      addKnown(map, v, &s);
    }
  };
  // Visit the blocks that overlap the box, or the stored blocks when there are fewer of those (a
  // box over the whole key range has 2^54 blocks: the loop over them never ended); cells absent
  // from the map are unknown.
  const BlockKey bmin = blockOf(lo), bmax = blockOf(hi);
  double box_blocks = 1.0;
  box_blocks *= static_cast<double>(int64_t{bmax.x} - bmin.x + 1);
  box_blocks *= static_cast<double>(int64_t{bmax.y} - bmin.y + 1);
  box_blocks *= static_cast<double>(int64_t{bmax.z} - bmin.z + 1);
  if (box_blocks > static_cast<double>(map.numBlocks())) {
    map.forEachBlock(addBlock);
  } else {
    for (int32_t bz = bmin.z; bz <= bmax.z; ++bz)
      for (int32_t by = bmin.y; by <= bmax.y; ++by)
        for (int32_t bx = bmin.x; bx <= bmax.x; ++bx) addBlock(map.findBlock(BlockKey{bx, by, bz}));
  }
  s.unknown = s.cells - known;
  s.entropy_bits += static_cast<double>(s.unknown);
  return s;
}

RegionStats knownStats(const OccupancyMap& map) {
  RegionStats s;
  map.forEachKnown([&](const VoxelKey&, float v) {
    ++s.cells;
    addKnown(map, v, &s);
  });
  return s;
}

}  // namespace csqmi::mapping
