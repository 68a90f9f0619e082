#include "change_tracker.hpp"

#include <set>

namespace csqmi::planning {

Eigen::AlignedBox3d blockBox(const mapping::BlockKey& b, double resolution_m) {
  const mapping::VoxelKey k0 = mapping::keyOf(b, 0);
  const Eigen::Vector3d lo = mapping::keyToMinCorner(k0, resolution_m);
  return Eigen::AlignedBox3d(lo,
                             lo + Eigen::Vector3d::Constant(resolution_m * mapping::kBlockEdge));
}

MapChanges ChangeTracker::collect(const mapping::OccupancyMap& map, bool first,
                                  const HeightBand& base_band) {
  // Ordered sets: the regions come out in packed-key order, so the later stages see them in the
  // same order at every run.
  std::set<uint64_t> obstacle_blocks, free_blocks;
  const bool covered = !first && have_cursor_ && map.changeLogCovers(log_cursor_);
  if (covered) {
    map.forEachStateChangeSince(log_cursor_, [&](const mapping::VoxelKey& k) {
      const uint64_t b = mapping::packBlockKey(mapping::blockOf(k));
      if (map.state(k) == mapping::CellState::kFree) {
        free_blocks.insert(b);
      } else {
        obstacle_blocks.insert(b);
      }
    });
  } else {
    // No log: every block written since the last look (all of them at the first step).
    map.forEachBlockChangedSince(first ? 0 : last_version_, [&](mapping::BlockView b) {
      free_blocks.insert(mapping::packBlockKey(b.key()));
      if (!first) obstacle_blocks.insert(mapping::packBlockKey(b.key()));
    });
  }
  last_version_ = map.version();
  const double res = map.resolution();
  MapChanges out;
  for (uint64_t b : obstacle_blocks) {
    out.obstacle_regions.push_back(blockBox(mapping::unpackBlockKey(b), res));
  }
  for (uint64_t b : free_blocks) {
    const Eigen::AlignedBox3d box = blockBox(mapping::unpackBlockKey(b), res);
    out.changed_regions.push_back(box);
    if (box.max().z() >= base_band.lo_m && box.min().z() <= base_band.hi_m) {
      out.free_regions.push_back(box);
    }
  }
  out.changed_regions.insert(out.changed_regions.end(), out.obstacle_regions.begin(),
                             out.obstacle_regions.end());
  return out;
}

}  // namespace csqmi::planning
