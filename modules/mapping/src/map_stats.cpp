#include "csqmi/mapping/map_stats.hpp"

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
  RegionStats s;
  s.cells = 1;
  for (int a = 0; a < 3; ++a) s.cells *= static_cast<size_t>(max_key[a] - min_key[a] + 1);
  // Visit only the blocks that overlap the box; cells absent from the map are unknown.
  const BlockKey bmin = blockOf(min_key), bmax = blockOf(max_key);
  size_t known = 0;
  for (int32_t bz = bmin.z; bz <= bmax.z; ++bz) {
    for (int32_t by = bmin.y; by <= bmax.y; ++by) {
      for (int32_t bx = bmin.x; bx <= bmax.x; ++bx) {
        const BlockView b = map.findBlock(BlockKey{bx, by, bz});
        if (b.numKnown() == 0) continue;
        const float* cells = b.cells();
        for (int c = 0; c < kBlockCells; ++c) {
          const float v = cells[c];
          if (!isKnownLogOdds(v)) continue;
          const VoxelKey k = keyOf(b.key(), c);
          if (k.x < min_key.x || k.x > max_key.x || k.y < min_key.y || k.y > max_key.y ||
              k.z < min_key.z || k.z > max_key.z) {
            continue;
          }
          ++known;
          addKnown(map, v, &s);
        }
      }
    }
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
