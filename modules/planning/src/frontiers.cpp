#include "csqmi/planning/frontiers.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "frontier_support.hpp"

namespace csqmi::planning {

using mapping::BlockView;
using mapping::OccupancyMap;
using mapping::VoxelKey;

using detail::BlockCache;

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
void FrontierConfig::validate() const {
  Validator v("FrontierConfig");
  v.requirePositive(cluster_radius_m, "cluster_radius_m");
  const Eigen::Vector3d& lo = box.min();
  const Eigen::Vector3d& hi = box.max();
  bool any_nan = false;
  int inverted = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::isnan(lo[a]) || std::isnan(hi[a])) any_nan = true;
    if (lo[a] > hi[a]) ++inverted;
  }
  v.check(!any_nan, "box", "has a NaN bound");
  v.check(any_nan || inverted == 0 || inverted == 3, "box",
          "has min > max on some axes but not on all (a box empty on every axis, e.g. "
          "default-constructed, means unbounded)");
  v.throwIfInvalid();
}

// ---------------------------------------------------------------------------------------------
namespace detail {}  // namespace detail

// ---------------------------------------------------------------------------------------------
FrontierTracker::FrontierTracker(FrontierConfig config) : config_(std::move(config)) {
  config_.validate();
}

void FrontierTracker::reset() {
  frontier_.reset(16);
  clearClusters();
  have_state_ = false;
  map_ = nullptr;
  cursor_ = 0;
}

void FrontierTracker::adoptMap(const OccupancyMap& map) {
  const double res = map.resolution();
  resolution_m_ = res;
  occupied_log_odds_ = map.logOddsParams().occupied;

  // Exploration box -> inclusive key range of the cells whose centre (keyToCenter) is inside.
  // Computed with the very expression keyToCenter uses, so a centre exactly on the box's face is
  // decided the same way as by Eigen's AlignedBox::contains on that centre.
  bounded_ = config_.bounded();
  if (bounded_) {
    const double lim = (mapping::kKeyLimit + 4.0) * res;
    for (int a = 0; a < 3; ++a) {
      const double lo = std::clamp(config_.box.min()[a], -lim, lim);
      const double hi = std::clamp(config_.box.max()[a], -lim, lim);
      int64_t i = static_cast<int64_t>(std::floor(lo / res - 0.5)) - 1;
      while ((static_cast<double>(i) + 0.5) * res < lo) ++i;
      int64_t j = static_cast<int64_t>(std::ceil(hi / res - 0.5)) + 1;
      while ((static_cast<double>(j) + 0.5) * res > hi) --j;
      i = std::max<int64_t>(i, -mapping::kKeyLimit);
      j = std::min<int64_t>(j, mapping::kKeyLimit - 1);
      if (i > j) {  // no cell centre inside: an empty (but bounded) range
        i = 1;
        j = 0;
      }
      box_lo_[a] = static_cast<int32_t>(i);
      box_hi_[a] = static_cast<int32_t>(j);
    }
  }

  // Radius in cells: integer squared distance, with a relative tolerance so that cells exactly
  // cluster_radius_m apart on the grid (0.4 m = 4 cells at 0.1 m) count as within.
  const double rc = std::min(config_.cluster_radius_m / res, 4.0 * mapping::kKeyLimit);
  radius_cells_sq_ = static_cast<int64_t>(std::floor(rc * rc * (1.0 + 1e-9)));
  int64_t r = static_cast<int64_t>(std::sqrt(static_cast<double>(radius_cells_sq_)));
  while (r * r > radius_cells_sq_) --r;
  while ((r + 1) * (r + 1) <= radius_cells_sq_) ++r;
  // A power of two >= the radius in cells: bucket indices are arithmetic shifts (floor division
  // for negative keys too), no integer division per cell.
  bucket_shift_ = 0;
  while ((int64_t{1} << bucket_shift_) < r && bucket_shift_ < 21) ++bucket_shift_;
}

FrontierUpdate FrontierTracker::update(const OccupancyMap& map) { return updateImpl(map, true); }

FrontierUpdate FrontierTracker::updateFromSnapshot(const OccupancyMap& map) {
  return updateImpl(map, false);
}

FrontierUpdate FrontierTracker::updateImpl(const OccupancyMap& map, bool require_same_object) {
  if (!have_state_ || map.resolution() != resolution_m_ ||
      map.logOddsParams().occupied != occupied_log_odds_ || (require_same_object && &map != map_) ||
      !map.changeLogCovers(cursor_)) {
    return rebuild(map);
  }
  FrontierUpdate out;
  const auto t0 = Clock::now();
  map_ = &map;
  added_.clear();
  removed_.clear();
  touched_.clear();
  const uint64_t end = map.changeLogEnd();
  visited_.reset(static_cast<size_t>(end - cursor_) * 2);

  BlockCache acc(map);
  const float occ = occupied_log_odds_;
  // Charrow et al. 2015, Sect. V: frontier = unknown with a known-free 6-neighbour. A state change
  // of cell c can only change this predicate for c and its 6 neighbours.
  // The predicate for cell k (packed p); `known` is its current knownness.
  auto test = [&](const VoxelKey& k, uint64_t p, bool known) {
    ++out.cells_examined;
    bool now = false;
    if (!known && inBox(k)) {
      for (const VoxelKey& n : mapping::neighbors6(k)) {
        const float* v = acc.findLogOdds(n);
        if (v != nullptr && !(*v > occ)) {
          now = true;
          break;
        }
      }
    }
    uint64_t* cur = frontier_.find(p);
    if (now) {
      if (cur == nullptr) {
        frontier_.insert(p, 0);
        added_.push_back(p);
      } else {
        touched_.push_back(*cur);  // still frontier, but its free neighbours may have changed
      }
    } else if (cur != nullptr) {
      removed_.push_back({p, *cur});
      frontier_.erase(p);
    }
  };
  // Pass 1: the changed cells themselves (deduplicated; the log may repeat a cell).
  log_cells_.clear();
  map.forEachStateChangeSince(cursor_, [&](const VoxelKey& c) {
    ++out.changes_read;
    const uint64_t p = mapping::packKey(c);
    if (!visited_.insert(p, 0)) return;
    log_cells_.push_back(c);
    test(c, p, acc.findLogOdds(c) != nullptr);
  });
  // Pass 2: their 6 neighbours. A neighbour that is known now and not in the log was known with
  // the same state at the last update, so it was not a frontier cell and still is not: skipped
  // without a lookup in the frontier set (most neighbours of new free space are free).
  for (const VoxelKey& c : log_cells_) {
    for (const VoxelKey& n : mapping::neighbors6(c)) {
      if (!mapping::isValidKey(n) || acc.findLogOdds(n) != nullptr) continue;
      const uint64_t p = mapping::packKey(n);
      if (!visited_.insert(p, 0)) continue;
      test(n, p, false);
    }
  }
  cursor_ = end;
  out.frontier_added = added_.size();
  out.frontier_removed = removed_.size();
  out.frontier_ms = msSince(t0);

  const auto t1 = Clock::now();
  maintainClusters(map, &out);
  out.cluster_ms = msSince(t1);
  return out;
}

size_t FrontierTracker::sweepFreeCells(const OccupancyMap& map, detail::PackedKeyMap* next) const {
  // Every known-free cell marks its unknown 6-neighbours inside the box. With a box, only
  // free cells within one cell of it can have a neighbour inside.
  BlockCache acc(map);
  const float occ = occupied_log_odds_;
  VoxelKey ilo(-mapping::kKeyLimit, -mapping::kKeyLimit, -mapping::kKeyLimit);
  VoxelKey ihi(mapping::kKeyLimit - 1, mapping::kKeyLimit - 1, mapping::kKeyLimit - 1);
  if (bounded_) {
    for (int a = 0; a < 3; ++a) {
      ilo[a] = box_lo_[a] - 1;
      ihi[a] = box_hi_[a] + 1;
    }
  }
  constexpr int E = mapping::kBlockEdge;
  size_t swept = 0;
  map.forEachBlock([&](BlockView b) {
    if (b.numKnown() == 0) return;
    const float* cells = b.cells();
    const VoxelKey first = mapping::keyOf(b.key(), 0);
    if (bounded_) {
      for (int a = 0; a < 3; ++a)
        if (first[a] + E - 1 < ilo[a] || first[a] > ihi[a]) return;
    }
    for (int i = 0; i < mapping::kBlockCells; ++i) {
      const float v = cells[i];
      if (!mapping::isKnownLogOdds(v) || v > occ) continue;  // free cells only
      const int lx = i & (E - 1), ly = (i >> mapping::kBlockBits) & (E - 1),
                lz = i >> (2 * mapping::kBlockBits);
      const VoxelKey k(first.x + lx, first.y + ly, first.z + lz);
      if (bounded_ &&
          (k.x < ilo.x || k.x > ihi.x || k.y < ilo.y || k.y > ihi.y || k.z < ilo.z || k.z > ihi.z))
        continue;
      ++swept;
      const int local[3] = {lx, ly, lz};
      const int stride[3] = {1, E, E * E};
      const auto nbs = mapping::neighbors6(k);
      for (int d = 0; d < 6; ++d) {
        const VoxelKey& n = nbs[d];
        if (!mapping::isValidKey(n) || !inBox(n)) continue;
        const int axis = d >> 1, step = (d & 1) ? 1 : -1;
        const int ln = local[axis] + step;
        const bool unknown = (ln >= 0 && ln < E)
                                 ? !mapping::isKnownLogOdds(cells[i + step * stride[axis]])
                                 : acc.findLogOdds(n) == nullptr;
        if (unknown) next->insert(mapping::packKey(n), 0);
      }
    }
  });
  return swept;
}

void FrontierTracker::replaceFrontierSet(detail::PackedKeyMap&& next) {
  // Difference to the previous set: kept cells keep their cluster id; new ones get 0.
  added_.clear();
  removed_.clear();
  touched_.clear();
  frontier_.forEach([&](uint64_t p, uint64_t id) {
    if (uint64_t* v = next.find(p)) {
      *v = id;
    } else {
      removed_.push_back({p, id});
    }
  });
  next.forEach([&](uint64_t p, uint64_t id) {
    if (id == 0) added_.push_back(p);
  });
  frontier_ = std::move(next);
}

FrontierUpdate FrontierTracker::rebuild(const OccupancyMap& map) {
  FrontierUpdate out;
  out.rebuilt = true;
  const auto t0 = Clock::now();
  const bool same_grid = have_state_ && map.resolution() == resolution_m_;
  if (!same_grid) {
    // Keys of another resolution name other cells: nothing carries over.
    for (const FrontierCluster& c : clusters_) out.clusters_removed.push_back(c.id);
    out.frontier_removed = frontier_.size();
    clearClusters();
    frontier_.reset(16);
  }
  adoptMap(map);
  map_ = &map;
  have_state_ = true;
  cursor_ = map.changeLogEnd();

  detail::PackedKeyMap next;
  next.reset(frontier_.size() + 1024);
  const size_t swept = sweepFreeCells(map, &next);
  replaceFrontierSet(std::move(next));
  if (same_grid) {
    out.frontier_added = added_.size();
    out.frontier_removed = removed_.size();
  } else {
    out.frontier_added = frontier_.size();
  }
  out.cells_examined = swept;  // free cells swept
  // A sweep does not know which kept cells border new free space: refresh every kept cluster.
  for (const FrontierCluster& c : clusters_) touched_.push_back(c.id);
  out.frontier_ms = msSince(t0);

  const auto t1 = Clock::now();
  maintainClusters(map, &out);
  out.cluster_ms = msSince(t1);
  return out;
}

}  // namespace csqmi::planning
