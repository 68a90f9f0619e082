#include "csqmi/planning/frontiers.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"

namespace csqmi::planning {

using mapping::BlockView;
using mapping::OccupancyMap;
using mapping::VoxelKey;

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Read cache of the last 16 blocks touched (direct-mapped by block key): the cells a frontier
// update reads are a changed cell and its 6 and 12 second neighbours, which straddle block borders
// often enough that OccupancyMap::ConstAccessor's single-block cache misses. Valid while the map
// is not written (the tracker only reads). Kept here rather than the map's CachedAccessor<4>,
// whose epoch check per read measured 5-7% slower on the frontier-set update (bench_frontiers).
class BlockCache {
 public:
  explicit BlockCache(const OccupancyMap& map) : map_(&map) {}
  [[nodiscard]] const float* findLogOdds(const VoxelKey& k) {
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
    BlockView block;
    bool valid = false;
  };
  const OccupancyMap* map_;
  Entry entries_[16];
};

// Axis directions of neighbors6(): -x, +x, -y, +y, -z, +z.
const Eigen::Vector3d kDirs[6] = {{-1, 0, 0}, {1, 0, 0},  {0, -1, 0},
                                  {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};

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

  // Sweep: every known-free cell marks its unknown 6-neighbours inside the box. With a box, only
  // free cells within one cell of it can have a neighbour inside.
  detail::PackedKeyMap next;
  next.reset(frontier_.size() + 1024);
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
        if (unknown) next.insert(mapping::packKey(n), 0);
      }
    }
  });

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

// ---------------------------------------------------------------------------------------------
uint64_t FrontierTracker::bucketOf(const VoxelKey& k) const {
  // >> of a negative int32 is an arithmetic shift (implementation-defined before C++20, arithmetic
  // in g++ and clang): floor(k / 2^shift).
  return mapping::packKey(
      VoxelKey(k.x >> bucket_shift_, k.y >> bucket_shift_, k.z >> bucket_shift_));
}

void FrontierTracker::clearClusters() {
  clusters_.clear();
  seed_heads_.reset(16);
  seed_nodes_.clear();
  seed_free_.clear();
}

void FrontierTracker::addSeed(const FrontierCluster& c) {
  uint32_t node;
  if (!seed_free_.empty()) {
    node = seed_free_.back();
    seed_free_.pop_back();
  } else {
    node = static_cast<uint32_t>(seed_nodes_.size());
    seed_nodes_.emplace_back();
  }
  const uint64_t bucket = bucketOf(c.seed);
  uint64_t* head = seed_heads_.find(bucket);
  seed_nodes_[node] = {c.seed, head ? static_cast<uint32_t>(*head) : kNoNode, c.id};
  if (head) {
    *head = node;
  } else {
    seed_heads_.insert(bucket, node);
  }
}

void FrontierTracker::removeSeed(const FrontierCluster& c) {
  const uint64_t bucket = bucketOf(c.seed);
  uint64_t* head = seed_heads_.find(bucket);
  if (head == nullptr) return;
  uint32_t prev = kNoNode;
  for (uint32_t n = static_cast<uint32_t>(*head); n != kNoNode; prev = n, n = seed_nodes_[n].next) {
    if (seed_nodes_[n].id != c.id) continue;
    if (prev == kNoNode) {
      if (seed_nodes_[n].next == kNoNode) {
        seed_heads_.erase(bucket);
      } else {
        *head = seed_nodes_[n].next;
      }
    } else {
      seed_nodes_[prev].next = seed_nodes_[n].next;
    }
    seed_free_.push_back(n);
    return;
  }
}

FrontierCluster* FrontierTracker::findCluster(uint64_t id) {
  auto it = std::lower_bound(clusters_.begin(), clusters_.end(), id,
                             [](const FrontierCluster& c, uint64_t v) { return c.id < v; });
  return (it != clusters_.end() && it->id == id) ? &*it : nullptr;
}

const FrontierCluster* FrontierTracker::cluster(uint64_t id) const {
  return const_cast<FrontierTracker*>(this)->findCluster(id);
}

uint64_t FrontierTracker::clusterOf(const VoxelKey& k) const {
  if (!mapping::isValidKey(k)) return 0;
  const uint64_t* v = frontier_.find(mapping::packKey(k));
  return v ? *v : 0;
}

std::vector<VoxelKey> FrontierTracker::frontierCells() const {
  std::vector<uint64_t> packed;
  packed.reserve(frontier_.size());
  frontier_.forEach([&](uint64_t p, uint64_t) { packed.push_back(p); });
  std::sort(packed.begin(), packed.end());
  std::vector<VoxelKey> out;
  out.reserve(packed.size());
  for (uint64_t p : packed) out.push_back(mapping::unpackKey(p));
  return out;
}

void FrontierTracker::computeFreeSide(const OccupancyMap& map, FrontierCluster* c) const {
  BlockCache acc(map);
  const float occ = map.logOddsParams().occupied;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  size_t faces = 0;
  for (const VoxelKey& k : c->cells) {
    const auto nbs = mapping::neighbors6(k);
    for (int d = 0; d < 6; ++d) {
      const float* v = acc.findLogOdds(nbs[d]);
      if (v != nullptr && !(*v > occ)) {
        sum += kDirs[d];
        ++faces;
      }
    }
  }
  const double n = sum.norm();
  c->free_side = n > 1e-9 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
  c->free_faces = faces;
}

void FrontierTracker::finishCluster(const OccupancyMap& map, FrontierCluster* c) const {
  const double res = resolution_m_;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  VoxelKey lo = c->cells.front(), hi = c->cells.front();
  for (const VoxelKey& k : c->cells) {
    sum += mapping::keyToCenter(k, res);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], k[a]);
      hi[a] = std::max(hi[a], k[a]);
    }
  }
  c->centroid = sum / static_cast<double>(c->cells.size());
  c->bounds =
      Eigen::AlignedBox3d(mapping::keyToMinCorner(lo, res),
                          mapping::keyToMinCorner(VoxelKey(hi.x + 1, hi.y + 1, hi.z + 1), res));
  c->small = c->cells.size() < config_.min_cluster_cells;
  computeFreeSide(map, c);
}

void FrontierTracker::maintainClusters(const OccupancyMap& map, FrontierUpdate* out) {
  // (a) Clusters that lost a cell.
  std::vector<uint64_t> dirty;
  for (const Removed& r : removed_)
    if (r.cluster_id != 0) dirty.push_back(r.cluster_id);
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  auto isDirty = [&](uint64_t id) { return std::binary_search(dirty.begin(), dirty.end(), id); };

  // (b) Clusters whose seed has a new frontier cell within the radius (greedy would have taken
  // it). Seeds are bucketed on a grid of edge 2^bucket_shift_ >= the radius in cells, so such seeds
  // lie in the 27 buckets around the new cell's bucket. New cells are grouped by bucket first.
  if (!added_.empty() && !clusters_.empty()) {
    std::vector<std::pair<uint64_t, uint64_t>> by_bucket;  // (bucket, packed cell)
    by_bucket.reserve(added_.size());
    for (uint64_t p : added_) by_bucket.emplace_back(bucketOf(mapping::unpackKey(p)), p);
    std::sort(by_bucket.begin(), by_bucket.end());
    std::vector<uint64_t> gained;
    for (size_t g0 = 0; g0 < by_bucket.size();) {
      size_t g1 = g0;
      while (g1 < by_bucket.size() && by_bucket[g1].first == by_bucket[g0].first) ++g1;
      const VoxelKey b = mapping::unpackKey(by_bucket[g0].first);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const VoxelKey nb(b.x + dx, b.y + dy, b.z + dz);
            if (!mapping::isValidKey(nb)) continue;
            const uint64_t* head = seed_heads_.find(mapping::packKey(nb));
            if (head == nullptr) continue;
            for (uint32_t n = static_cast<uint32_t>(*head); n != kNoNode; n = seed_nodes_[n].next) {
              const SeedNode& sn = seed_nodes_[n];
              if (isDirty(sn.id)) continue;
              for (size_t g = g0; g < g1; ++g) {
                if (withinRadius(sn.seed, mapping::unpackKey(by_bucket[g].second))) {
                  gained.push_back(sn.id);
                  break;
                }
              }
            }
          }
      g0 = g1;
    }
    if (!gained.empty()) {
      dirty.insert(dirty.end(), gained.begin(), gained.end());
      std::sort(dirty.begin(), dirty.end());
      dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
    }
  }

  // Dissolve: the remaining cells of dirty clusters (those not removed from the frontier set) go
  // back to the pool with the new frontier cells.
  std::vector<uint64_t> gone;
  gone.reserve(removed_.size());
  for (const Removed& r : removed_) gone.push_back(r.packed);
  std::sort(gone.begin(), gone.end());
  std::vector<uint64_t> pool = added_;
  for (uint64_t id : dirty) {
    FrontierCluster* c = findCluster(id);
    if (c == nullptr) continue;
    removeSeed(*c);
    for (const VoxelKey& k : c->cells) {
      const uint64_t p = mapping::packKey(k);
      if (!std::binary_search(gone.begin(), gone.end(), p)) pool.push_back(p);
    }
    out->clusters_removed.push_back(id);
  }
  if (!dirty.empty()) {  // one stable pass keeps clusters_ sorted by id
    clusters_.erase(std::remove_if(clusters_.begin(), clusters_.end(),
                                   [&](const FrontierCluster& c) { return isDirty(c.id); }),
                    clusters_.end());
  }
  std::sort(out->clusters_removed.begin(), out->clusters_removed.end());

  // Kept clusters next to a change: recompute the free side (cells and id unchanged).
  std::sort(touched_.begin(), touched_.end());
  touched_.erase(std::unique(touched_.begin(), touched_.end()), touched_.end());
  for (uint64_t id : touched_) {
    if (id == 0 || isDirty(id)) continue;
    FrontierCluster* c = findCluster(id);
    if (c == nullptr) continue;
    const Eigen::Vector3d before = c->free_side;
    const size_t faces = c->free_faces;
    computeFreeSide(map, c);
    if (c->free_faces != faces || c->free_side != before) out->clusters_refreshed.push_back(id);
  }

  // Greedy clustering of the pool (Charrow et al. 2015, Sect. V): the smallest packed key still
  // unclustered is the seed; it takes every unclustered pool cell within the radius. Pool cells
  // are bucketed on the same grid as the seeds (bucket edge >= the radius in cells), so the cells
  // within the radius of a seed lie in the 27 buckets around the seed's bucket.
  std::sort(pool.begin(), pool.end());
  pool.erase(std::unique(pool.begin(), pool.end()), pool.end());
  const size_t n = pool.size();
  pool_keys_.resize(n);
  pool_order_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    pool_keys_[i] = mapping::unpackKey(pool[i]);
    pool_order_[i] = {bucketOf(pool_keys_[i]), static_cast<uint32_t>(i)};
  }
  std::sort(pool_order_.begin(), pool_order_.end());
  pool_buckets_.reset(n);
  for (size_t a = 0; a < n;) {
    size_t b = a;
    while (b < n && pool_order_[b].first == pool_order_[a].first) ++b;
    pool_buckets_.insert(pool_order_[a].first, (static_cast<uint64_t>(a) << 32) | b);
    a = b;
  }
  pool_taken_.assign(n, 0);
  std::vector<uint32_t> members;
  for (size_t idx = 0; idx < n; ++idx) {
    if (pool_taken_[idx]) continue;
    pool_taken_[idx] = 1;
    const VoxelKey seed = pool_keys_[idx];
    members.assign(1, static_cast<uint32_t>(idx));
    const VoxelKey sb = mapping::unpackKey(bucketOf(seed));
    // Every untaken pool cell has a larger packed key than the seed, so z >= seed.z (packKey is
    // z-major): the buckets below the seed's hold none.
    for (int dz = 0; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const VoxelKey nb(sb.x + dx, sb.y + dy, sb.z + dz);
          if (!mapping::isValidKey(nb)) continue;
          const uint64_t* range = pool_buckets_.find(mapping::packKey(nb));
          if (range == nullptr) continue;
          for (size_t t = *range >> 32, e = *range & 0xFFFFFFFFu; t < e; ++t) {
            const uint32_t j = pool_order_[t].second;
            if (!pool_taken_[j] && withinRadius(seed, pool_keys_[j])) {
              pool_taken_[j] = 1;
              members.push_back(j);
            }
          }
        }
    std::sort(members.begin(), members.end());  // pool order = ascending packed key
    FrontierCluster c;
    c.id = next_id_++;
    c.seed = seed;
    c.cells.reserve(members.size());
    for (uint32_t j : members) {
      c.cells.push_back(pool_keys_[j]);
      if (uint64_t* v = frontier_.find(pool[j])) *v = c.id;
    }
    finishCluster(map, &c);
    addSeed(c);
    out->clusters_added.push_back(c.id);
    clusters_.push_back(std::move(c));  // ids increase: clusters_ stays sorted by id
  }
}

// ---------------------------------------------------------------------------------------------
std::vector<VoxelKey> freeNeighbors(const OccupancyMap& map, const FrontierCluster& cluster) {
  BlockCache acc(map);
  const float occ = map.logOddsParams().occupied;
  std::vector<uint64_t> packed;
  for (const VoxelKey& k : cluster.cells) {
    for (const VoxelKey& n : mapping::neighbors6(k)) {
      const float* v = acc.findLogOdds(n);
      if (v != nullptr && !(*v > occ)) packed.push_back(mapping::packKey(n));
    }
  }
  std::sort(packed.begin(), packed.end());
  packed.erase(std::unique(packed.begin(), packed.end()), packed.end());
  std::vector<VoxelKey> out;
  out.reserve(packed.size());
  for (uint64_t p : packed) out.push_back(mapping::unpackKey(p));
  return out;
}

}  // namespace csqmi::planning
